#include "app/run/vtk_output.hpp"

#include <cstdio>
#include <functional>
#include <sstream>

#include "sim/profiles.hpp"
#include "sim/protocol.hpp"
#include "sim/atomic_file.hpp"

namespace fs = std::filesystem;

namespace couette::app {

namespace {

// Shortest text that reads back to the same float or double (%.9g, %.17g).
struct Fmt {
  std::ostringstream& os;
  void operator()(float v) { put("%.9g", double(v)); }
  void operator()(double v) { put("%.17g", v); }
  void operator()(std::uint32_t v) { os << v << ' '; }
  void put(const char* f, double v) {
    char b[32];
    std::snprintf(b, sizeof b, f, v);
    os << b << ' ';
  }
};

template <class T, class Get>
void array(std::ostringstream& os, const char* type, const char* name, int comps, std::size_t n,
           Get get) {
  // NumberOfTuples: field data (TimeValue, ...) is read as empty without it.
  os << "<DataArray type=\"" << type << "\" Name=\"" << name << "\" NumberOfComponents=\"" << comps
     << "\" NumberOfTuples=\"" << n / comps << "\" format=\"ascii\">\n";
  Fmt f{os};
  for (std::size_t k = 0; k < n; ++k) f(static_cast<T>(get(k)));
  os << "\n</DataArray>\n";
}

void field_data(std::ostringstream& os, const Snapshot& s) {
  os << "<FieldData>\n";
  array<double>(os, "Float64", "TimeValue", 1, 1, [&](std::size_t) { return s.time; });
  array<double>(os, "Float64", "step", 1, 1, [&](std::size_t) { return double(s.step); });
  array<double>(os, "Float64", "wall_travel", 1, 1, [&](std::size_t) { return s.wall_travel; });
  os << "</FieldData>\n";
}

const char* kHead =
    "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
    "byte_order=\"LittleEndian\">\n<PolyData>\n";
const char* kTail = "</PolyData>\n</VTKFile>\n";

// Points on z = 0, and `cells` cells of `per` consecutive points each (verts or lines).
void points_and_cells(std::ostringstream& os, const char* cell_kind, std::size_t npts,
                      std::size_t per, const std::function<double(std::size_t, int)>& coord) {
  os << "<Points>\n";
  array<double>(os, "Float64", "Points", 3, npts * 3,
                [&](std::size_t k) { return k % 3 == 2 ? 0.0 : coord(k / 3, int(k % 3)); });
  os << "</Points>\n<" << cell_kind << ">\n";
  array<std::uint32_t>(os, "Int64", "connectivity", 1, npts, [](std::size_t k) { return k; });
  array<std::uint32_t>(os, "Int64", "offsets", 1, npts / per,
                       [&](std::size_t k) { return (k + 1) * per; });
  os << "</" << cell_kind << ">\n";
}

} // namespace

std::string grains_vtp(const Snapshot& s) {
  const std::size_t n = s.x.size();
  std::vector<std::uint32_t> contacts(n, 0);
  for (const auto& c : s.contacts) {
    ++contacts[c.i];
    ++contacts[c.j];
  }
  std::ostringstream os;
  os << kHead;
  field_data(os, s);
  os << "<Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n << "\">\n";
  os << "<PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  array<float>(os, "Float32", "radius", 1, n, [&](std::size_t i) { return s.r[i]; });
  array<float>(os, "Float32", "velocity", 3, 3 * n, [&](std::size_t k) {
    return k % 3 == 0 ? s.vx[k / 3] : k % 3 == 1 ? s.vy[k / 3] : 0.0f;
  });
  array<float>(os, "Float32", "spin", 1, n, [&](std::size_t i) { return s.spin[i]; });
  array<std::uint32_t>(os, "UInt8", "kind", 1, n,
                       [&](std::size_t i) { return std::uint32_t(s.kind[i]); });
  array<std::uint32_t>(os, "UInt32", "id", 1, n,
                       [&](std::size_t i) { return s.id.empty() ? std::uint32_t(i) : s.id[i]; });
  array<std::uint32_t>(os, "UInt32", "contacts", 1, n, [&](std::size_t i) { return contacts[i]; });
  array<float>(os, "Float32", "sliding_share", 1, n,
               [&](std::size_t i) { return s.sliding_fraction[i]; });
  os << "</PointData>\n";
  points_and_cells(os, "Verts", n, 1,
                   [&](std::size_t i, int c) { return double(c == 0 ? s.x[i] : s.y[i]); });
  os << "</Piece>\n" << kTail;
  return os.str();
}

std::string contacts_vtp(const Snapshot& s) {
  const auto& cs = s.contacts;
  const std::size_t n = cs.size();
  auto id = [&](std::uint32_t i) { return s.id.empty() ? i : s.id[i]; };
  std::ostringstream os;
  os << kHead;
  field_data(os, s);
  os << "<Piece NumberOfPoints=\"" << 2 * n << "\" NumberOfLines=\"" << n << "\">\n";
  os << "<CellData Scalars=\"fn\">\n";
  array<float>(os, "Float32", "fn", 1, n, [&](std::size_t k) { return cs[k].fn; });
  array<float>(os, "Float32", "ft", 1, n, [&](std::size_t k) { return cs[k].ft; });
  array<float>(os, "Float32", "mobilised", 1, n, [&](std::size_t k) { return cs[k].mobilised; });
  array<std::uint32_t>(os, "UInt8", "sliding", 1, n,
                       [&](std::size_t k) { return std::uint32_t(cs[k].sliding); });
  array<std::uint32_t>(os, "UInt32", "grain_i", 1, n, [&](std::size_t k) { return id(cs[k].i); });
  array<std::uint32_t>(os, "UInt32", "grain_j", 1, n, [&](std::size_t k) { return id(cs[k].j); });
  os << "</CellData>\n";
  points_and_cells(os, "Lines", 2 * n, 2, [&](std::size_t p, int c) {
    const auto& k = cs[p / 2];
    const bool second = p % 2;
    return double(c == 0 ? (second ? k.x1 : k.x0) : (second ? k.y1 : k.y0));
  });
  os << "</Piece>\n" << kTail;
  return os.str();
}

std::string profiles_vtp(const SnapshotProfiles& p) {
  const std::vector<double>* r = p.column("r");
  const std::size_t n = r ? r->size() : 0;
  std::ostringstream os;
  os << kHead << "<Piece NumberOfPoints=\"" << n << "\" NumberOfLines=\"" << (n > 1 ? 1 : 0)
     << "\">\n<PointData>\n";
  for (std::size_t k = 0; k < p.names.size(); ++k)
    array<double>(os, "Float64", p.names[k].c_str(), 1, n,
                  [&](std::size_t b) { return p.columns[k][b]; });
  os << "</PointData>\n<Points>\n";
  array<double>(os, "Float64", "Points", 3, 3 * n,
                [&](std::size_t k) { return k % 3 == 0 ? (*r)[k / 3] : 0.0; });
  os << "</Points>\n<Lines>\n";
  // One polyline through every bin, so ParaView's "Plot Data" or "Plot Over Line" shows it.
  array<std::uint32_t>(os, "Int64", "connectivity", 1, n > 1 ? n : 0,
                       [](std::size_t k) { return k; });
  array<std::uint32_t>(os, "Int64", "offsets", 1, n > 1 ? 1 : 0, [&](std::size_t) { return n; });
  os << "</Lines>\n</Piece>\n" << kTail;
  return os.str();
}

VtkSeries::VtkSeries(fs::path out_dir) : out_(std::move(out_dir)), dir_(out_ / "vtk") {
  fs::create_directories(dir_);
}

void VtkSeries::add(const Snapshot& s) {
  char name[32];
  const int k = frames();
  std::snprintf(name, sizeof name, "%06d.vtp", k);
  write_file_atomic((dir_ / (std::string("grains_") + name)).string(), grains_vtp(s));
  write_file_atomic((dir_ / (std::string("contacts_") + name)).string(), contacts_vtp(s));
  times_.push_back(s.time);
  std::ostringstream os;
  os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n<Collection>\n";
  for (int f = 0; f < frames(); ++f) {
    char t[32], file[32];
    std::snprintf(t, sizeof t, "%.17g", times_[f]);
    std::snprintf(file, sizeof file, "%06d.vtp", f);
    os << "<DataSet timestep=\"" << t << "\" part=\"0\" name=\"grains\" file=\"vtk/grains_" << file
       << "\"/>\n";
    os << "<DataSet timestep=\"" << t << "\" part=\"1\" name=\"contacts\" file=\"vtk/contacts_"
       << file << "\"/>\n";
  }
  os << "</Collection>\n</VTKFile>\n";
  write_file_atomic((out_ / "couette.pvd").string(), os.str());
}

int VtkSeries::write_profiles() const {
  int n = 0;
  for (const char* base : {"profiles", "profiles_fine"}) {
    const fs::path csv = out_ / (std::string(base) + ".csv");
    std::error_code ec;
    if (!fs::exists(csv, ec)) continue;
    write_file_atomic((out_ / (std::string(base) + ".vtp")).string(),
                      profiles_vtp(read_csv(csv.string())));
    ++n;
  }
  return n;
}

} // namespace couette::app
