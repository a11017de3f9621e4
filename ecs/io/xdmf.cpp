#include "ecs/io/xdmf.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <vector>

#include "ecs/io/h5.hpp"

// XDMF model and format: https://www.xdmf.org/index.php/XDMF_Model_and_Format.
//
// Every DataItem written here is a whole HDF5 dataset whose Dimensions are that dataset's: no HyperSlab, no
// Function. ParaView 5.11 has two XDMF readers and they agree on nothing else: the XDMF 2 reader
// (XDMFReader) needs a HyperSlab's outer Dimensions to be the selection's and crashes on a mismatch, and the
// XDMF 3 readers (Xdmf3ReaderS/T) ask an array for its number type before reading it, which a HyperSlab or a
// Function item does not have until it is read: "Skipping unrecognized array type [None]", no points and no
// point arrays. A frame of an H5MD value dataset (frames, N, ...) is therefore given to both as a dataset of
// its own: a virtual dataset (HDF5 1.10) in the index file beside the XDMF, which maps that frame of run.h5
// and copies nothing. The index also holds the connectivity (0 1 2 ..., also virtual, over one shared
// array) and, for /pairs frames without `segment`, the end points of the pair lines (x_i, x_i + branch),
// the one derived array, since neither reader can add two arrays.
namespace densus {
namespace {

// Minimal RAII over the HDF5 ids used here.
struct Id {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Id() {
    if (id >= 0) close(id);
  }
};

struct H5File {
  std::string path;
  hid_t id;

  bool has(const std::string& p) const {
    // H5Lexists needs every parent to exist: walk the path.
    std::string sub;
    std::stringstream ss(p);
    for (std::string part; std::getline(ss, part, '/');) {
      if (part.empty()) continue;
      sub += "/" + part;
      if (H5Lexists(id, sub.c_str(), H5P_DEFAULT) <= 0) return false;
    }
    return true;
  }
  std::vector<hsize_t> dims(const std::string& p) const {
    Id d{H5Dopen2(id, p.c_str(), H5P_DEFAULT), H5Dclose};
    if (d.id < 0) throw XdmfError(path + ": cannot open dataset " + p);
    Id s{H5Dget_space(d.id), H5Sclose};
    std::vector<hsize_t> out(H5Sget_simple_extent_ndims(s.id));
    H5Sget_simple_extent_dims(s.id, out.data(), nullptr);
    return out;
  }
  template <class T>
  std::vector<T> read(const std::string& p, hid_t type) const {
    const auto n = dims(p);
    hsize_t total = 1;
    for (hsize_t k : n) total *= k;
    std::vector<T> v(total);
    Id d{H5Dopen2(id, p.c_str(), H5P_DEFAULT), H5Dclose};
    if (total && H5Dread(d.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      throw XdmfError(path + ": cannot read " + p);
    return v;
  }
  double attr_double(const std::string& obj, const char* name) const {
    double v = 0;
    Id a{H5Aopen_by_name(id, obj.c_str(), name, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
    if (a.id < 0 || H5Aread(a.id, H5T_NATIVE_DOUBLE, &v) < 0)
      throw XdmfError(path + ": " + obj + " has no numeric attribute '" + name + "'");
    return v;
  }
  std::vector<std::string> children(const std::string& group) const {
    Id g{H5Gopen2(id, group.c_str(), H5P_DEFAULT), H5Gclose};
    H5G_info_t info;
    H5Gget_info(g.id, &info);
    std::vector<std::string> names;
    for (hsize_t k = 0; k < info.nlinks; ++k) {
      char buf[256];
      H5Lget_name_by_idx(g.id, ".", H5_INDEX_NAME, H5_ITER_INC, k, buf, sizeof buf, H5P_DEFAULT);
      names.emplace_back(buf);
    }
    return names;
  }
  // "Float" / "Int" and the precision of a dataset, as XDMF names them.
  std::string number_type(const std::string& p) const {
    Id d{H5Dopen2(id, p.c_str(), H5P_DEFAULT), H5Dclose};
    Id t{H5Dget_type(d.id), H5Tclose};
    const bool integer = H5Tget_class(t.id) == H5T_INTEGER;
    return std::string("NumberType=\"") + (integer ? "Int" : "Float") + "\" Precision=\"" +
           std::to_string(H5Tget_size(t.id)) + "\"";
  }
};

std::string join(const std::vector<hsize_t>& v) {
  std::string s;
  for (std::size_t k = 0; k < v.size(); ++k) s += (k ? " " : "") + std::to_string(v[k]);
  return s;
}

const std::string kInt64 = "NumberType=\"Int\" Precision=\"8\"";
const std::string kFloat64 = "NumberType=\"Float\" Precision=\"8\"";

// A whole dataset `path` of `file` (as the XDMF names it), with its dimensions and number type.
std::string item(const std::string& file, const std::string& path, const std::vector<hsize_t>& dims,
                 const std::string& type) {
  return "<DataItem Dimensions=\"" + join(dims) + "\" " + type + " Format=\"HDF\">" + file + ":" + path +
         "</DataItem>";
}

std::string attribute(const std::string& name, const std::string& type, const char* center, const std::string& item) {
  return "<Attribute Name=\"" + name + "\" AttributeType=\"" + type + "\" Center=\"" + center + "\">" + item +
         "</Attribute>\n";
}

// The index file: virtual views of run.h5 and the little the XDMF needs besides.
class Index {
 public:
  Index(const H5File& run, std::string path, std::string run_ref, hsize_t iota_length)
      : run_(run), path_(std::move(path)), name_(std::filesystem::path(path_).filename().string()),
        run_ref_(std::move(run_ref)), file_(path_) {
    std::vector<int64_t> iota(iota_length);
    std::iota(iota.begin(), iota.end(), int64_t(0));
    h5::write(file_.id(), "iota", {iota_length}, iota.data(), true);
    iota_length_ = iota_length;
  }
  const std::string& name() const { return name_; }
  void commit() { file_.commit(); }

  // `at`: a view of frame `frame` of the run's dataset `source` (frames, ...), shaped as one frame.
  void frame(const std::string& at, const std::string& source, hsize_t frame) {
    const auto d = run_.dims(source);
    std::vector<hsize_t> start(d.size(), 0), count = d;
    start[0] = frame;
    count[0] = 1;
    Id type{source_type(source), H5Tclose};
    view(at, std::vector<hsize_t>(d.begin() + 1, d.end()), type.id, run_ref_, source, d, start, count);
  }
  // `at`: 0 1 2 ... shaped `dims` (a view of the shared iota).
  void connectivity(const std::string& at, const std::vector<hsize_t>& dims) {
    const hsize_t n = std::accumulate(dims.begin(), dims.end(), hsize_t(1), std::multiplies<>());
    view(at, dims, H5T_STD_I64LE, ".", "/iota", {iota_length_}, {0}, {n});
  }
  void write(const std::string& at, const std::vector<hsize_t>& dims, const std::vector<double>& v) {
    parent(at);
    h5::write(file_.id(), at, dims, v.data(), true);
  }

 private:
  hid_t source_type(const std::string& source) const {
    Id d{H5Dopen2(run_.id, source.c_str(), H5P_DEFAULT), H5Dclose};
    if (d.id < 0) throw XdmfError(run_.path + ": cannot open dataset " + source);
    return H5Dget_type(d.id);
  }
  void parent(const std::string& at) {
    const std::string dir = std::filesystem::path(at).parent_path().generic_string();
    if (!dir.empty() && dir != "/") h5::group(file_.id(), dir);
  }
  // A virtual dataset `at` (dims, type) mapping the selection start/count of `source` (extent `extent`) in
  // `source_file` (relative to the index, or "." for the index itself).
  void view(const std::string& at, const std::vector<hsize_t>& dims, hid_t type, const std::string& source_file,
            const std::string& source, const std::vector<hsize_t>& extent, const std::vector<hsize_t>& start,
            const std::vector<hsize_t>& count) {
    parent(at);
    Id vspace{H5Screate_simple(int(dims.size()), dims.data(), nullptr), H5Sclose};
    Id sspace{H5Screate_simple(int(extent.size()), extent.data(), nullptr), H5Sclose};
    Id dcpl{H5Pcreate(H5P_DATASET_CREATE), H5Pclose};
    if (vspace.id < 0 || sspace.id < 0 || dcpl.id < 0 ||
        H5Sselect_hyperslab(sspace.id, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr) < 0 ||
        H5Pset_virtual(dcpl.id, vspace.id, source_file.c_str(), source.c_str(), sspace.id) < 0)
      throw XdmfError(path_ + ": cannot map " + source + " into " + at);
    Id d{H5Dcreate2(file_.id(), at.c_str(), type, vspace.id, H5P_DEFAULT, dcpl.id, H5P_DEFAULT), H5Dclose};
    if (d.id < 0) throw XdmfError(path_ + ": cannot create " + at);
  }

  const H5File& run_;
  std::string path_, name_, run_ref_;
  h5::AtomicFile file_;
  hsize_t iota_length_ = 0;
};

struct PairFrame {
  std::string name;
  hsize_t rows;
  bool segment;  // run.h5 has the line ends; else position_i and branch
};

void particles(std::ostream& o, const H5File& f, Index& idx, XdmfStats& st) {
  const std::string g = "/particles/grains/";
  if (!f.has(g + "position/value")) return;
  const auto d = f.dims(g + "position/value");
  const hsize_t frames = d[0], n = d[1];
  const auto time = f.read<double>(g + "position/time", H5T_NATIVE_DOUBLE);
  const std::string& x = idx.name();
  idx.connectivity("/particles/vertices", {n});
  const std::string topology = item(x, "/particles/vertices", {n}, kInt64);
  o << "<Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (hsize_t k = 0; k < frames; ++k) {
    char frame[24];
    std::snprintf(frame, sizeof frame, "%06llu", static_cast<unsigned long long>(k));
    const std::string at = std::string("/particles/") + frame + "/";
    auto view = [&](const std::string& element) {
      const std::string src = g + element + "/value";
      idx.frame(at + element, src, k);
      const auto sd = f.dims(src);
      return item(x, at + element, std::vector<hsize_t>(sd.begin() + 1, sd.end()), f.number_type(src));
    };
    o << "<Grid Name=\"particles_" << k << "\" GridType=\"Uniform\">\n<Time Value=\"" << time.at(k) << "\"/>\n";
    o << "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\">" << topology
      << "</Topology>\n";
    o << "<Geometry GeometryType=\"XYZ\">" << view("position") << "</Geometry>\n";
    for (const char* v : {"velocity", "angular_velocity", "force"})
      if (f.has(g + v + "/value")) o << attribute(v, "Vector", "Node", view(v));
    for (const char* s : {"radius", "id", "body"})
      if (f.has(g + s + "/value")) o << attribute(s, "Scalar", "Node", view(s));
    o << "</Grid>\n";
  }
  o << "</Grid>\n";
  st.particle_frames = int(frames);
}

void pairs(std::ostream& o, const H5File& f, const std::string& ref, Index& idx, const std::vector<PairFrame>& frames,
           XdmfStats& st) {
  if (frames.empty()) return;
  const std::string& x = idx.name();
  o << "<Grid Name=\"pairs\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const PairFrame& fr : frames) {
    const std::string p = "/pairs/" + fr.name + "/";
    const hsize_t m = fr.rows;
    o << "<Grid Name=\"pairs_" << fr.name << "\" GridType=\"Uniform\">\n<Time Value=\""
      << f.attr_double("/pairs/" + fr.name, "time") << "\"/>\n";
    // points 2k, 2k+1 are the ends of row k: x_i and x_i + branch
    idx.connectivity(p + "lines", {m, 2});
    o << "<Topology TopologyType=\"Polyline\" NumberOfElements=\"" << m << "\" NodesPerElement=\"2\">"
      << item(x, p + "lines", {m, 2}, kInt64) << "</Topology>\n<Geometry GeometryType=\"XYZ\">";
    if (fr.segment) {
      o << item(ref, p + "segment", f.dims(p + "segment"), f.number_type(p + "segment"));
    } else {
      const auto xi = f.read<double>(p + "position_i", H5T_NATIVE_DOUBLE);
      const auto b = f.read<double>(p + "branch", H5T_NATIVE_DOUBLE);
      if (xi.size() != 3 * m || b.size() != 3 * m)
        throw XdmfError(f.path + ": " + p + "position_i and branch must be " + std::to_string(m) + " x 3");
      std::vector<double> seg(6 * m);
      for (hsize_t r = 0; r < m; ++r)
        for (int c = 0; c < 3; ++c) {
          seg[6 * r + c] = xi[3 * r + c];
          seg[6 * r + 3 + c] = xi[3 * r + c] + b[3 * r + c];
        }
      idx.write(p + "segment", {2 * m, 3}, seg);
      o << item(x, p + "segment", {2 * m, 3}, kFloat64);
    }
    o << "</Geometry>\n";
    for (const char* v :
         {"normal", "branch", "v_t", "v_t_lub", "f_contact", "f_lub_normal", "f_lub_shear", "torque_i", "torque_j"})
      if (f.has(p + v)) o << attribute(v, "Vector", "Cell", item(ref, p + v, f.dims(p + v), f.number_type(p + v)));
    for (const char* s : {"gap", "v_n", "v_n_lub", "lub_power", "slip_work", "contact", "id_i", "id_j", "body"})
      if (f.has(p + s)) o << attribute(s, "Scalar", "Cell", item(ref, p + s, f.dims(p + s), f.number_type(p + s)));
    o << "</Grid>\n";
    ++st.pair_frames;
  }
  o << "</Grid>\n";
}

}  // namespace

std::string xdmf_index_path(const std::string& xdmf_path) { return xdmf_path + ".h5"; }

XdmfStats write_xdmf(const std::string& h5_path, const std::string& xdmf_path) {
  namespace fs = std::filesystem;
  H5File f{h5_path, -1};
  {
    // HDF5 prints its own error stack on failure: silence it, our message names the file.
    H5E_auto2_t func;
    void* data;
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    f.id = H5Fopen(h5_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    H5Eset_auto2(H5E_DEFAULT, func, data);
  }
  if (f.id < 0) throw XdmfError(h5_path + ": cannot open as HDF5");
  Id file{f.id, H5Fclose};
  const fs::path base = fs::absolute(xdmf_path).parent_path();
  const std::string ref = fs::relative(fs::absolute(h5_path), base).generic_string();
  XdmfStats st;

  // What there is to describe, and the longest connectivity it needs.
  const std::string g = "/particles/grains/";
  hsize_t longest = f.has(g + "position/value") ? f.dims(g + "position/value").at(1) : 0;
  std::vector<PairFrame> pair_frames;
  if (f.has("/pairs"))
    for (const std::string& name : f.children("/pairs")) {
      const std::string p = "/pairs/" + name + "/";
      const bool seg = f.has(p + "segment"), pos = f.has(p + "position_i") && f.has(p + "branch");
      if ((!seg && !pos) || !f.has(p + "gap")) {
        ++st.pair_frames_skipped;
        continue;
      }
      pair_frames.push_back({name, f.dims(p + "gap").at(0), seg});
      longest = std::max(longest, 2 * pair_frames.back().rows);
    }
  if (!f.has(g + "position/value") && pair_frames.empty())
    throw XdmfError(h5_path + ": no /particles/grains/position frames and no /pairs frame with geometry");

  Index idx(f, xdmf_index_path(xdmf_path), ref, longest);
  std::ostringstream o;
  o.precision(17);
  o << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n";
  particles(o, f, idx, st);
  pairs(o, f, ref, idx, pair_frames, st);
  o << "</Domain>\n</Xdmf>\n";
  idx.commit();
  const std::string tmp = xdmf_path + ".tmp";
  {
    std::ofstream out(tmp);
    out << o.str();
    if (!out.flush()) throw XdmfError(tmp + ": cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, xdmf_path, ec);
  if (ec) throw XdmfError(xdmf_path + ": cannot rename from " + tmp + ": " + ec.message());
  return st;
}

}  // namespace densus
