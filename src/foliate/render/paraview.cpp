#include "foliate/render/paraview.hpp"

#include <cstdint>
#include <cstdio>
#include <string>
#include <system_error>
#include <vector>

#include "foliate/core/atomic_file.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/core/little_endian.hpp"

namespace foliate {
namespace {

/// The appended section of a VTK XML file in raw encoding: each array is its byte count (UInt64, the file's
/// header_type) followed by its bytes, little endian, and a DataArray names its block by the offset of that
/// count from the first byte after the section's "_".
class AppendedData {
 public:
  /// The DataArray element for `values` (type `type`, `components` per tuple), its data added to the section.
  template <typename T>
  std::string array(const char* type, const char* name, int components, const std::vector<T>& values) {
    std::string element = std::string("<DataArray type=\"") + type + "\" Name=\"" + name + "\"";
    if (components > 1) element += " NumberOfComponents=\"" + std::to_string(components) + "\"";
    element += " format=\"appended\" offset=\"" + std::to_string(bytes_.size()) + "\"/>\n";
    put_le(bytes_, std::uint64_t(values.size() * sizeof(T)));
    for (const T& v : values) put_le(bytes_, v);
    return element;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

/// One closed surface as VTK XML PolyData, binary (raw appended data: Float64 points and parameter, exact;
/// Int32 connectivity and offsets, as the mesh's own indices), the leaf parameter as a point array (ParaView
/// colours by it) and the leaf index as field data.
std::string polydata(const SurfaceMesh& mesh, double parameter, int leaf_index) {
  AppendedData data;
  std::string s;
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
    s += "<PointData Scalars=\"parameter\">\n";
    s += data.array("Float64", "parameter", 1, std::vector<double>(mesh.vertices.size(), parameter));
    s += "</PointData>\n";
  }
  std::vector<double> points;
  points.reserve(3 * mesh.vertices.size());
  for (const Vec3& p : mesh.vertices) points.insert(points.end(), {p.x(), p.y(), p.z()});
  s += "<Points>\n" + data.array("Float64", "Points", 3, points) + "</Points>\n";
  std::vector<std::int32_t> connectivity, offsets;
  connectivity.reserve(3 * mesh.faces.size());
  offsets.reserve(mesh.faces.size());
  for (const Face& f : mesh.faces) {
    connectivity.insert(connectivity.end(), {f[0], f[1], f[2]});
    offsets.push_back(std::int32_t(connectivity.size()));
  }
  s += "<Polys>\n" + data.array("Int32", "connectivity", 1, connectivity) +
       data.array("Int32", "offsets", 1, offsets) + "</Polys>\n";
  s += "</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_";
  s += data.bytes();
  s += "\n</AppendedData>\n</VTKFile>\n";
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
