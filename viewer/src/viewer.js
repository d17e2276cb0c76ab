// foliate's viewer: the leaves of one foliation as three.js meshes, a slider over the leaves, a clipping
// plane and toggles. Embedded in viewer.html by foliate::write_viewer_html together with three.js and
// the page's data (see src/foliate/render/viewer.cpp for its format).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

// The same polynomial fit of viridis as the PNG sections (src/foliate/render/cross_section.cpp).
const VIRIDIS = [
  [0.2777273272234177, 0.005407344544966578, 0.3340998053353061],
  [0.1050930431085774, 1.404613529898575, 1.384590162594685],
  [-0.3308618287255563, 0.214847559468213, 0.09509516302823659],
  [-4.634230498983486, -5.799100973351585, -19.33244095627987],
  [6.228269936347081, 14.17993336680509, 56.69055260068105],
  [4.776384997670288, -13.74514537774601, -65.35303263337234],
  [-5.435455855934631, 4.645852612178535, 26.3124352495832],
];

export function viridis(t) {
  t = Math.min(1, Math.max(0, t));
  return [0, 1, 2].map((k) => {
    let x = VIRIDIS[6][k];
    for (let i = 5; i >= 0; --i) x = VIRIDIS[i][k] + t * x;
    return Math.min(1, Math.max(0, x));
  });
}

function decode(base64, Type) {
  const text = atob(base64);
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; ++i) bytes[i] = text.charCodeAt(i);
  return new Type(bytes.buffer);
}

function geometry(mesh) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(decode(mesh.positions, Float32Array), 3));
  g.setIndex(new THREE.BufferAttribute(decode(mesh.indices, Uint32Array), 1));
  g.computeVertexNormals();
  g.computeBoundingSphere();
  return g;
}

function colour(rgb, factor = 1) {
  return new THREE.Color().setRGB(rgb[0] * factor, rgb[1] * factor, rgb[2] * factor, THREE.SRGBColorSpace);
}

export function start(container, data) {
  const $ = (id) => document.getElementById(id);
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  renderer.setSize(container.clientWidth, container.clientHeight);
  renderer.localClippingEnabled = true;
  container.appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xffffff);
  const lo = new THREE.Vector3(...data.boxMin);
  const hi = new THREE.Vector3(...data.boxMax);
  const centre = new THREE.Vector3(...data.centre);
  const radius = Math.max(0.5 * hi.distanceTo(lo), 1e-9);

  const camera = new THREE.PerspectiveCamera(35, container.clientWidth / container.clientHeight, radius / 100, radius * 100);
  camera.position.set(1.2, -2.2, 1.9).normalize().multiplyScalar(radius * 2.9);
  camera.up.set(0, 0, 1);
  camera.lookAt(0, 0, 0);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x555555, 1.6));
  const headlight = new THREE.DirectionalLight(0xffffff, 1.6);
  headlight.position.set(0.3, 0.5, 1);
  camera.add(headlight);
  scene.add(camera);

  // Clipping keeps the side where normal . p + constant >= 0: at first the half below the plane, which the
  // camera, above it, looks into.
  const clipPlane = new THREE.Plane(new THREE.Vector3(0, 0, -1), 0);
  const clipping = [];

  // Each leaf: front faces in its viridis colour, back faces (seen where the plane cuts it open) darker.
  const leaves = data.leaves.map((leaf) => {
    const g = geometry(leaf);
    const rgb = viridis(leaf.parameter);
    const group = new THREE.Group();
    group.add(new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color: colour(rgb), side: THREE.FrontSide, clippingPlanes: clipping })));
    group.add(new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color: colour(rgb, 0.45), side: THREE.BackSide, clippingPlanes: clipping })));
    scene.add(group);
    return { group, parameter: leaf.parameter };
  });

  let input = null;
  if (data.input) {
    input = new THREE.Mesh(geometry(data.input), new THREE.MeshLambertMaterial({
      color: 0x888888, transparent: true, opacity: 0.18, depthWrite: false, side: THREE.DoubleSide, clippingPlanes: clipping }));
    input.renderOrder = 1;
    scene.add(input);
  }
  const injection = new THREE.Mesh(new THREE.SphereGeometry(radius * 0.015, 24, 12), new THREE.MeshBasicMaterial({ color: 0xd7191c }));
  injection.position.set(...data.injection).sub(centre);
  injection.renderOrder = 2;
  scene.add(injection);

  const controls = new OrbitControls(camera, renderer.domElement);
  controls.enableDamping = false;

  let frames = 0;
  let pending = false;
  function renderNow() {
    pending = false;
    renderer.render(scene, camera);
    frames += 1;
  }
  function requestRender() {
    if (!pending) {
      pending = true;
      requestAnimationFrame(renderNow);
    }
  }
  controls.addEventListener('change', requestRender);

  const leafSlider = $('leaf');
  leafSlider.max = String(Math.max(0, leaves.length - 1));
  const gradient = [];
  for (let k = 0; k <= 10; ++k) gradient.push(`rgb(${viridis(k / 10).map((c) => Math.round(255 * c)).join(',')}) ${k * 10}%`);
  $('colourbar').style.background = `linear-gradient(to right, ${gradient.join(', ')})`;

  // The clipping plane starts through the injection point, like the PNG sections, and moves back there
  // when its axis changes. The page starts with it on and every leaf shown (viewer.html's checked boxes), so
  // the first view is the paper's Figure 1: the outer leaves cut open around the inner ones.
  const injectionAt = (axis) => {
    const span = hi.getComponent(axis) - lo.getComponent(axis);
    return span > 0 ? Math.round((1000 * (data.injection[axis] - lo.getComponent(axis))) / span) : 500;
  };
  $('clip-position').value = String(injectionAt(Number($('clip-axis').value)));
  $('clip-axis').addEventListener('change', () => {
    $('clip-position').value = String(injectionAt(Number($('clip-axis').value)));
  });

  function update() {
    const current = Number(leafSlider.value);
    const nested = $('nested').checked;
    leaves.forEach((leaf, i) => { leaf.group.visible = nested ? i >= current : i === current; });
    $('leaf-readout').textContent = leaves.length
      ? `${current + 1} of ${leaves.length}, parameter ${leaves[current].parameter.toFixed(3)}`
      : 'none';

    const axis = Number($('clip-axis').value);
    const s = Number($('clip-position').value) / 1000;
    const at = lo.getComponent(axis) + s * (hi.getComponent(axis) - lo.getComponent(axis));
    const normal = new THREE.Vector3().setComponent(axis, $('clip-flip').checked ? 1 : -1);
    // Geometry is stored relative to the centre, so the plane moves with it.
    clipPlane.set(normal, -normal.getComponent(axis) * (at - centre.getComponent(axis)));
    clipping.length = 0;
    if ($('clip').checked) clipping.push(clipPlane);
    $('clip-readout').textContent = `${'xyz'[axis]} = ${at.toPrecision(4)}`;

    if (input) input.visible = $('show-input').checked;
    injection.visible = $('show-injection').checked;
    requestRender();
  }
  for (const id of ['leaf', 'nested', 'clip', 'clip-axis', 'clip-flip', 'clip-position', 'show-input', 'show-injection']) {
    $(id).addEventListener('input', update);
    $(id).addEventListener('change', update);
  }
  window.addEventListener('resize', () => {
    camera.aspect = container.clientWidth / container.clientHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(container.clientWidth, container.clientHeight);
    requestRender();
  });
  update();

  // For tests and the console: how many frames were drawn, and a way to draw one now.
  window.foliateViewer = {
    get frames() { return frames; },
    leafCount: leaves.length,
    threeVersion: data.threeVersion,
    renderNow,
  };
}
