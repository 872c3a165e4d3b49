// VTK XML files (dump.hpp): the disks and the contacts of a frame as ASCII UnstructuredGrids
// (.vtu), and a trajectory as a ParaView collection (.pvd) of them.
#include <cmath>

#include "dilatancy/dump.hpp"

namespace dilatancy {

namespace {

constexpr const char* kHead =
    "<?xml version=\"1.0\"?>\n"
    "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
    "  <UnstructuredGrid>\n";
constexpr const char* kTail = "  </UnstructuredGrid>\n</VTKFile>\n";

// A DataArray of `components` values per tuple, from `value(k, c)`, a line per `rows` of
// `per_row` values (k the row; per_row = components unless a flat array is written in groups).
template <class Value>
void array(std::string& out, const char* type, const char* name, int components, std::size_t rows,
           Value value, int per_row = 0) {
  out += "        <DataArray type=\"";
  out += type;
  out += "\" Name=\"";
  out += name;
  out += "\"";
  if (components > 1) out += " NumberOfComponents=\"" + std::to_string(components) + "\"";
  out += " format=\"ascii\">\n";
  if (per_row == 0) per_row = components;
  for (std::size_t k = 0; k < rows; ++k) {
    out += "         ";
    for (int c = 0; c < per_row; ++c) {
      out += ' ';
      out += value(k, c);
    }
    out += '\n';
  }
  out += "        </DataArray>\n";
}

std::string num(double v) { return format_number(v); }
std::string num(unsigned long long v) { return std::to_string(v); }

void field_data(std::string& out, const Frame& f) {
  out += "    <FieldData>\n"
         "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">" +
         num(f.time) +
         "</DataArray>\n"
         "      <DataArray type=\"Int64\" Name=\"step\" NumberOfTuples=\"1\" format=\"ascii\">" +
         std::to_string(f.step) + "</DataArray>\n    </FieldData>\n";
}

// Cells of `points_per_cell` consecutive points each, of VTK type `cell_type`.
void cells(std::string& out, std::size_t n_cells, int points_per_cell, int cell_type) {
  out += "      <Cells>\n";
  const auto ppc = static_cast<unsigned long long>(points_per_cell);
  array(out, "Int64", "connectivity", 1, n_cells,
        [&](std::size_t k, int c) { return num(k * ppc + static_cast<unsigned long long>(c)); }, points_per_cell);
  array(out, "Int64", "offsets", 1, n_cells, [&](std::size_t k, int) { return num((k + 1) * ppc); });
  const std::string type = std::to_string(cell_type);
  array(out, "UInt8", "types", 1, n_cells, [&](std::size_t, int) { return type; });
  out += "      </Cells>\n";
}

std::string xml_attr(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

std::string vtu_disks(const Frame& f) {
  const std::size_t n = f.disks.size();
  const auto& d = f.disks;
  std::string out = kHead;
  field_data(out, f);
  out += "    <Piece NumberOfPoints=\"" + std::to_string(n) + "\" NumberOfCells=\"" + std::to_string(n) + "\">\n";
  out += "      <PointData Scalars=\"diameter\" Vectors=\"velocity\">\n";
  array(out, "Int64", "id", 1, n, [&](std::size_t k, int) { return num(static_cast<unsigned long long>(d[k].id)); });
  array(out, "Int32", "kind", 1, n, [&](std::size_t k, int) { return std::to_string(static_cast<int>(d[k].kind)); });
  array(out, "Float64", "velocity", 3, n,
        [&](std::size_t k, int c) { return num(c == 0 ? d[k].vx : c == 1 ? d[k].vy : 0.0); });
  array(out, "Float64", "omega", 1, n, [&](std::size_t k, int) { return num(d[k].omega); });
  array(out, "Float64", "diameter", 1, n, [&](std::size_t k, int) { return num(d[k].diameter); });
  array(out, "Float64", "force", 3, n,
        [&](std::size_t k, int c) { return num(c == 0 ? d[k].fx : c == 1 ? d[k].fy : 0.0); });
  array(out, "Float64", "torque", 1, n, [&](std::size_t k, int) { return num(d[k].torque); });
  out += "      </PointData>\n      <Points>\n";
  array(out, "Float64", "Points", 3, n,
        [&](std::size_t k, int c) { return num(c == 0 ? d[k].x : c == 1 ? d[k].y : 0.0); });
  out += "      </Points>\n";
  cells(out, n, 1, 1);  // VTK_VERTEX
  out += "    </Piece>\n";
  out += kTail;
  return out;
}

std::string vtu_contacts(const Frame& f) {
  const std::size_t m = f.contacts.size();
  const auto& c = f.contacts;
  // The second end: j's periodic image nearest to i (j itself unless the contact crosses a seam).
  std::vector<double> jx(m), jy(m);
  for (std::size_t k = 0; k < m; ++k) {
    const FrameDisk &a = f.disks[c[k].i], &b = f.disks[c[k].j];
    const double sx = f.lx * std::nearbyint((b.x - a.x) / f.lx);
    jx[k] = sx != 0 ? b.x - sx : b.x;
    const double sy = f.periodic_y ? f.ly * std::nearbyint((b.y - a.y) / f.ly) : 0.0;
    jy[k] = sy != 0 ? b.y - sy : b.y;
  }
  std::string out = kHead;
  field_data(out, f);
  out += "    <Piece NumberOfPoints=\"" + std::to_string(2 * m) + "\" NumberOfCells=\"" + std::to_string(m) + "\">\n";
  out += "      <CellData Scalars=\"normal\">\n";
  array(out, "Int64", "id1", 1, m, [&](std::size_t k, int) { return num(static_cast<unsigned long long>(f.disks[c[k].i].id)); });
  array(out, "Int64", "id2", 1, m, [&](std::size_t k, int) { return num(static_cast<unsigned long long>(f.disks[c[k].j].id)); });
  array(out, "Float64", "normal", 1, m, [&](std::size_t k, int) { return num(c[k].normal); });
  array(out, "Float64", "tangential", 1, m, [&](std::size_t k, int) { return num(c[k].tangential); });
  array(out, "UInt8", "sliding", 1, m, [&](std::size_t k, int) { return std::string(c[k].sliding ? "1" : "0"); });
  out += "      </CellData>\n      <Points>\n";
  array(out, "Float64", "Points", 3, 2 * m, [&](std::size_t p, int comp) {
    const std::size_t k = p / 2;
    const bool second = p % 2 == 1;
    if (comp == 2) return num(0.0);
    const FrameDisk& a = f.disks[c[k].i];
    if (comp == 0) return num(second ? jx[k] : a.x);
    return num(second ? jy[k] : a.y);
  });
  out += "      </Points>\n";
  cells(out, m, 2, 3);  // VTK_LINE
  out += "    </Piece>\n";
  out += kTail;
  return out;
}

std::string pvd_collection(const std::vector<PvdEntry>& entries) {
  std::string out =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const PvdEntry& e : entries) {
    const std::string t = num(e.time);
    out += "    <DataSet timestep=\"" + t + "\" group=\"\" part=\"0\" file=\"" + xml_attr(e.disks_file) + "\"/>\n";
    out += "    <DataSet timestep=\"" + t + "\" group=\"\" part=\"1\" file=\"" + xml_attr(e.contacts_file) + "\"/>\n";
  }
  out += "  </Collection>\n</VTKFile>\n";
  return out;
}

std::string vtu_contacts_path(const std::string& disks_path) {
  const std::string ext = ".vtu";
  if (disks_path.size() > ext.size() && disks_path.compare(disks_path.size() - ext.size(), ext.size(), ext) == 0)
    return disks_path.substr(0, disks_path.size() - ext.size()) + ".contacts.vtu";
  return disks_path + ".contacts.vtu";
}

}  // namespace dilatancy
