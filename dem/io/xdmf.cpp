#include "dem/io/xdmf.hpp"

#include "dem/io/hdf5_file.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace dem::io {

namespace {

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
    case '&':
      out += "&amp;";
      break;
    case '<':
      out += "&lt;";
      break;
    case '>':
      out += "&gt;";
      break;
    case '"':
      out += "&quot;";
      break;
    case '\'':
      out += "&apos;";
      break;
    default:
      out += c;
    }
  }
  return out;
}

std::string exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v); // round-trips the double
  return buf;
}

/// The HDF5 file as the XDMF file should name it: relative to the XDMF file's folder.
std::string reference(const std::string& h5_path, const std::string& xdmf_path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path h5 = fs::absolute(h5_path, ec);
  const fs::path dir = fs::absolute(xdmf_path, ec).parent_path();
  fs::path rel = h5.lexically_relative(dir);
  return (rel.empty() ? h5 : rel).generic_string();
}

void data_item(std::ostream& os, const std::string& indent, const std::string& dims, const char* number_type,
               int precision, const std::string& h5, const std::string& dataset) {
  os << indent << "<DataItem Format=\"HDF\" Dimensions=\"" << dims << "\" NumberType=\"" << number_type
     << "\" Precision=\"" << precision << "\">" << h5 << ':' << dataset << "</DataItem>\n";
}

} // namespace

void write_xdmf(const std::string& h5_path, const std::string& xdmf_path) {
  const Hdf5File file = Hdf5File::open(h5_path);
  const Hdf5Group snapshots = file.group("snapshots");
  const std::string h5 = xml_escape(reference(h5_path, xdmf_path));

  std::ostringstream os;
  os << "<?xml version=\"1.0\" ?>\n"
     << "<Xdmf Version=\"3.0\">\n"
     << "  <Domain>\n"
     << "    <Grid Name=\"spheres\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  double last_time = -std::numeric_limits<double>::infinity();
  for (const std::string& name : snapshots.children()) {
    const Hdf5Group g = snapshots.open_group(name);
    const double time = g.double_attribute("time");
    // ParaView's readers turn frames at one time into an unreadable multiblock: keep the first.
    if (!(time > last_time)) continue;
    last_time = time;
    const std::size_t m = g.open_dataset("sphere_radius").rows();
    const std::string path = xml_escape(g.path()), n = std::to_string(m);
    os << "      <Grid Name=\"" << xml_escape(name) << "\" GridType=\"Uniform\">\n"
       << "        <Time Value=\"" << exact(g.double_attribute("time"))
       << "\"/>\n"
       // One vertex cell per sphere, numbered implicitly: no connectivity array is stored.
       << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
       << "\" NodesPerElement=\"1\"/>\n"
       << "        <Geometry GeometryType=\"XYZ\">\n";
    data_item(os, "          ", n + " 3", "Float", 8, h5, path + "/sphere_position");
    os << "        </Geometry>\n";
    const struct {
      const char* name;
      const char* dataset;
      const char* type;
      int precision;
    } attributes[] = {{"radius", "sphere_radius", "Float", 8},
                      {"speed", "sphere_speed", "Float", 8},
                      {"body", "sphere_body", "Int", 4}};
    for (const auto& a : attributes) {
      os << "        <Attribute Name=\"" << a.name << "\" AttributeType=\"Scalar\" Center=\"Node\">\n";
      data_item(os, "          ", n, a.type, a.precision, h5, path + "/" + a.dataset);
      os << "        </Attribute>\n";
    }
    os << "      </Grid>\n";
  }
  os << "    </Grid>\n"
     << "  </Domain>\n"
     << "</Xdmf>\n";

  std::ofstream out(xdmf_path, std::ios::binary | std::ios::trunc);
  out << os.str();
  out.close();
  if (!out) throw std::runtime_error(xdmf_path + ": cannot write the XDMF file");
}

} // namespace dem::io
