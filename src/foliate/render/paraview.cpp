#include "foliate/render/paraview.hpp"

#include <charconv>
#include <cstdio>
#include <string>
#include <system_error>

#include "foliate/core/atomic_file.hpp"
#include "foliate/core/errors.hpp"

namespace foliate {
namespace {

/// Shortest text that reads back to the same double (std::to_chars), so the files lose nothing.
void put_number(std::string& out, double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

/// One closed surface as VTK XML PolyData (ASCII): points, triangles as polys, the leaf parameter
/// as a point array (ParaView colours by it) and the leaf index as field data.
std::string polydata(const SurfaceMesh& mesh, double parameter, int leaf_index) {
  std::string s;
  s.reserve(mesh.vertices.size() * 60 + mesh.faces.size() * 30 + 1024);
  s += "<?xml version=\"1.0\"?>\n";
  s += "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  s += "<PolyData>\n";
  if (leaf_index >= 0) {
    s += "<FieldData>\n<DataArray type=\"Int32\" Name=\"leaf_index\" NumberOfTuples=\"1\" format=\"ascii\">";
    s += std::to_string(leaf_index) + "</DataArray>\n</FieldData>\n";
  }
  s += "<Piece NumberOfPoints=\"" + std::to_string(mesh.vertices.size()) +
       "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
       "NumberOfStrips=\"0\" NumberOfPolys=\"" +
       std::to_string(mesh.faces.size()) + "\">\n";
  if (leaf_index >= 0) {
    s += "<PointData Scalars=\"parameter\">\n<DataArray type=\"Float64\" Name=\"parameter\" "
         "format=\"ascii\">\n";
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      put_number(s, parameter);
      s += (i % 16 == 15) ? '\n' : ' ';
    }
    s += "\n</DataArray>\n</PointData>\n";
  }
  s += "<Points>\n<DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& p : mesh.vertices) {
    put_number(s, p.x());
    s += ' ';
    put_number(s, p.y());
    s += ' ';
    put_number(s, p.z());
    s += '\n';
  }
  s +=
      "</DataArray>\n</Points>\n<Polys>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const Face& f : mesh.faces)
    s += std::to_string(f[0]) + ' ' + std::to_string(f[1]) + ' ' + std::to_string(f[2]) + '\n';
  s += "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
    s += std::to_string(3 * (i + 1));
    s += (i % 16 == 15) ? '\n' : ' ';
  }
  s += "\n</DataArray>\n</Polys>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  return s;
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  write_file_atomically(
      path, [&](std::ostream& out) { out.write(text.data(), static_cast<std::streamsize>(text.size())); });
}

std::string leaf_file_name(std::size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "leaf_%04zu.vtp", i);
  return buf;
}

}  // namespace

void write_paraview_series(const std::filesystem::path& dir, const RenderInput& in) {
  validate_render_input(in);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw OutputError("cannot create the folder " + dir.string());

  std::string pvd =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  pvd += "<Collection>\n";
  for (std::size_t i = 0; i < in.leaves.size(); ++i) {
    const std::string name = leaf_file_name(i);
    write_text(dir / name, polydata(in.leaves[i], in.parameters[i], static_cast<int>(i)));
    pvd += "<DataSet timestep=\"" + std::to_string(i) + "\" group=\"\" part=\"0\" file=\"" + name + "\"/>\n";
  }
  pvd += "</Collection>\n</VTKFile>\n";
  if (!in.input.empty()) write_text(dir / "input.vtp", polydata(in.input, 0.0, -1));
  // Last, so a .pvd never names a leaf file that is not there.
  write_text(dir / "leaves.pvd", pvd);
}

}  // namespace foliate
