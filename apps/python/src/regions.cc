// α and regions: the scaling factor α of link shapes in a convex region with its gradient, and
// the free region around a seed segment in a point cloud.
#include <memory>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "convert.h"
#include "spatialchain/regions/kdtree_cloud.h"
#include "spatialchain/regions/link_seed.h"
#include "spatialchain/regions/obstacle_box.h"
#include "spatialchain/regions/region_builder.h"
#include "spatialchain/sos/alpha.h"
#include "spatialchain/sos/region.h"

namespace spatialchain::python {
namespace {

// region: a FreeRegion, a dict {A, b, center?} or a tuple (A, b[, center]).
ConvexRegion RegionArg(const py::handle& region) {
  py::object A, b, c = py::none();
  if (py::isinstance<Region>(region)) {
    const Region& r = region.cast<const Region&>();
    if (!r.usable()) {
      throw std::invalid_argument("region: the free region is not usable (" +
                                  std::string(ToString(r.status)) + ": " + r.message + ")");
    }
    return ConvexRegion::FromHalfspaces(r.A, r.b, r.center);
  }
  if (py::isinstance<py::dict>(region)) {
    const py::dict d = py::reinterpret_borrow<py::dict>(region);
    RejectUnknownKeys(d, {"A", "b", "center", "vertices", "volume"}, "region");
    A = DictGet(d, "A");
    b = DictGet(d, "b");
    c = DictGet(d, "center");
  } else if (py::isinstance<py::tuple>(region) || py::isinstance<py::list>(region)) {
    const py::sequence s = py::reinterpret_borrow<py::sequence>(region);
    if (s.size() < 2 || s.size() > 3) {
      throw std::invalid_argument("region: expected (A, b) or (A, b, center)");
    }
    A = s[0];
    b = s[1];
    if (s.size() == 3) c = s[2];
  } else {
    throw std::invalid_argument("region: expected a FreeRegion, a dict {A, b, center} or (A, b)");
  }
  if (A.is_none() || b.is_none()) throw std::invalid_argument("region: expected 'A' and 'b'");
  const Eigen::MatrixXd AA = MatrixArg(A, "region.A", -1, 3);
  const Eigen::VectorXd bb = VectorArg(b, "region.b", static_cast<int>(AA.rows()));
  try {
    if (c.is_none()) return ConvexRegion::FromHalfspaces(AA, bb);
    return ConvexRegion::FromHalfspaces(AA, bb, Vector3Arg(c, "region.center"));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("region: ") + e.what());
  }
}

// shape: a SPEC string ("box:0.1,0.1,0.2") or a list of them (one link of several shapes);
// shape_origin: the shapes' pose in the link frame (7 or 4x4), identity by default.
std::vector<PlacedShape> ShapesArg(const py::handle& shape, const py::handle& origin) {
  std::vector<std::string> specs;
  if (py::isinstance<py::str>(shape)) {
    specs.push_back(shape.cast<std::string>());
  } else if (py::isinstance<py::sequence>(shape)) {
    int i = 0;
    for (const auto& s : shape) specs.push_back(StringArg(s, "shape[" + std::to_string(i++) + "]"));
  } else {
    throw std::invalid_argument(
        "shape: expected a SPEC string such as 'box:0.1,0.1,0.2' or a list");
  }
  if (specs.empty()) throw std::invalid_argument("shape: expected at least one shape");
  const Eigen::Isometry3d T =
      origin.is_none() ? Eigen::Isometry3d::Identity() : PoseArg(origin, "shape_origin");
  std::vector<PlacedShape> out;
  for (const auto& s : specs) {
    try {
      out.push_back({"", "python", Shape::Parse(s), T});
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("shape: ") + e.what());
    }
  }
  return out;
}

py::dict Alpha(const py::handle& shape, const py::handle& region, const py::handle& pose,
               const std::string& method, const py::handle& shape_origin) {
  const std::vector<PlacedShape> shapes = ShapesArg(shape, shape_origin);
  const ConvexRegion r = RegionArg(region);
  const Eigen::Isometry3d T = PoseArg(pose, "pose");
  AlphaOptions options;
  try {
    options = ParseAlphaMethod(method);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("method: ") + e.what());
  }
  const AlphaModel model(shapes, options);
  AlphaResult a;
  {
    py::gil_scoped_release release;  // SOS: SDPs of milliseconds
    a = model.Evaluate(r, T.linear(), T.translation());
  }
  py::dict out;
  out["alpha"] = a.alpha;
  out["gradient"] = Eigen::VectorXd(a.gradient);
  out["status"] = std::string(AlphaStatusName(a.status));
  out["active_face"] = a.active_face;
  out["active_shape"] = a.active_shape;
  out["argmax"] = Eigen::VectorXd(a.argmax_body);
  out["message"] = a.message;
  out["method"] = AlphaMethodName(options);
  return out;
}

LinkSeed SeedArg(const py::handle& segment, const py::handle& box, const py::handle& keep_points,
                 const py::handle& keep_radii) {
  // [[x1, y1, z1], [x2, y2, z2]] or the 6 numbers flat.
  const py::object flat =
      py::isinstance<py::str>(segment)
          ? py::reinterpret_borrow<py::object>(segment)
          : py::module_::import("numpy").attr("asarray")(segment).attr("reshape")(-1);
  const Eigen::VectorXd s = VectorArg(flat, "segment");
  if (s.size() != 6) {
    throw std::invalid_argument("segment: expected 6 numbers [[x1, y1, z1], [x2, y2, z2]], got " +
                                std::to_string(s.size()));
  }
  LinkSeed seed;
  seed.p1 = s.head<3>();
  seed.p2 = s.tail<3>();
  seed.box = Vector3Arg(box, "box");
  if (!keep_points.is_none()) {
    seed.keep_points = MatrixArg(keep_points, "keep_points", -1, 3).transpose();
    seed.keep_radii = keep_radii.is_none() ? Eigen::VectorXd::Zero(seed.keep_points.cols())
                                           : VectorArg(keep_radii, "keep_radii",
                                                       static_cast<int>(seed.keep_points.cols()));
  }
  std::string why;
  if (!seed.IsValid(&why)) throw std::invalid_argument("segment/box: " + why);
  return seed;
}

Region FreeRegion(const py::handle& cloud, const py::handle& segment, const py::handle& box,
                  const std::string& method, double resolution, double margin, int max_planes,
                  const py::handle& bounds, const py::handle& keep_points,
                  const py::handle& keep_radii) {
  const Eigen::MatrixXd points = MatrixArg(cloud, "cloud", -1, 3);
  const LinkSeed seed = SeedArg(segment, box, keep_points, keep_radii);
  RegionOptions options;
  try {
    options.method = ParseRegionMethod(method);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("method: ") + e.what());
  }
  options.resolution = resolution;
  options.margin = margin;
  options.max_planes = max_planes;
  if (!bounds.is_none()) {
    const Eigen::VectorXd v = VectorArg(bounds, "bounds", 6);
    options.use_bounds = true;
    options.bounds = Eigen::AlignedBox3d(v.head<3>(), v.tail<3>());
  }
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("options: " + why);
  PointCloud pc = points.transpose();
  py::gil_scoped_release release;
  const KdTreeCloud tree(std::move(pc));
  return BuildRegion(tree, seed, options);
}

Eigen::MatrixXd SampleBoxes(const py::handle& boxes, double resolution) {
  std::vector<ObstacleBox> list;
  int i = 0;
  for (const auto& h : boxes) {
    const std::string field = "boxes[" + std::to_string(i++) + "]";
    if (!py::isinstance<py::dict>(h)) throw std::invalid_argument(field + ": expected a dict");
    const py::dict d = py::reinterpret_borrow<py::dict>(h);
    RejectUnknownKeys(d, {"center", "half_extents", "size", "yaw"}, field);
    ObstacleBox b;
    if (!d.contains("center")) throw std::invalid_argument(field + ": missing 'center'");
    b.center = Vector3Arg(d["center"], field + ".center");
    if (d.contains("half_extents")) {
      b.half_extents = Vector3Arg(d["half_extents"], field + ".half_extents");
    } else if (d.contains("size")) {
      b.half_extents = 0.5 * Vector3Arg(d["size"], field + ".size");
    } else {
      throw std::invalid_argument(field + ": missing 'half_extents' (or 'size')");
    }
    if (d.contains("yaw")) b.yaw = NumberArg(d["yaw"], field + ".yaw");
    std::string why;
    if (!b.IsValid(&why)) throw std::invalid_argument(field + ": " + why);
    list.push_back(b);
  }
  if (!(resolution > 0.0)) throw std::invalid_argument("resolution: expected > 0");
  return SampleBoxSurfaces(list, resolution).transpose();
}

Eigen::MatrixXd VertexRows(const Region& r) { return r.vertices.transpose(); }

}  // namespace

void BindRegions(py::module_& m) {
  py::class_<Region>(m, "FreeRegion", "A convex free region {x : A x <= b} (free_region).")
      .def_property_readonly("status",
                             [](const Region& r) { return std::string(ToString(r.status)); })
      .def_property_readonly("message", [](const Region& r) { return r.message; })
      .def_property_readonly("usable", &Region::usable)
      .def_property_readonly("safe", &Region::safe)
      .def_property_readonly("A", [](const Region& r) { return Eigen::MatrixXd(r.A); })
      .def_property_readonly("b", [](const Region& r) { return r.b; })
      .def_property_readonly("vertices", &VertexRows, "V-representation, (M, 3).")
      .def_property_readonly("faces", [](const Region& r) { return r.faces; })
      .def_property_readonly("volume", [](const Region& r) { return r.volume; })
      .def_property_readonly(
          "center", [](const Region& r) { return Eigen::VectorXd(r.center); },
          "Centroid: the origin of the alpha frame.")
      .def_property_readonly("min_clearance", [](const Region& r) { return r.min_clearance; })
      .def_property_readonly("cloud_points", [](const Region& r) { return r.cloud_points; })
      .def_property_readonly("obstacle_planes", [](const Region& r) { return r.obstacle_planes; })
      .def_property_readonly("clamped_planes", [](const Region& r) { return r.clamped_planes; })
      .def_property_readonly("build_time_us", [](const Region& r) { return r.build_time_us; })
      .def(
          "contains",
          [](const Region& r, const py::handle& x, double tol) {
            return r.Contains(Vector3Arg(x, "x"), tol);
          },
          py::arg("x"), py::arg("tolerance") = 0.0)
      .def("__repr__", [](const Region& r) {
        return "<spatialchain.FreeRegion " + std::string(ToString(r.status)) + ": " +
               std::to_string(r.A.rows()) + " faces, volume " + std::to_string(r.volume) + ">";
      });

  m.def("alpha", &Alpha, py::arg("shape"), py::arg("region"), py::arg("pose"),
        py::arg("method") = "closed", py::arg("shape_origin") = py::none(),
        R"(The scaling factor alpha of a link in a convex region (alpha <= 1: inside).

shape: SPEC string ('box:a,b,c', 'sphere:r', 'cylinder:r,l', 'capsule:r,l', 'ellipsoid:a,b,c',
'superellipsoid:a,b,c,p', 'polytope:x,y,z;...') or a list of them; region: a FreeRegion, a dict
{A, b, center} or (A, b[, center]) (centre default: the polytope's centroid); pose: the link
frame [px, py, pz, qx, qy, qz, qw] or 4x4; method: closed | sos-csdp | sos-dsdp.
Returns dict: alpha, gradient (6: [d/dp world; d/dtheta body]), status, active_face,
active_shape, argmax (body frame), message, method.)");
  m.def("free_region", &FreeRegion, py::arg("cloud"), py::arg("segment"),
        py::arg("box") = Eigen::Vector3d(0.4, 0.3, 0.3), py::arg("method") = "ellipsoid",
        py::kw_only(), py::arg("resolution") = 0.05, py::arg("margin") = 0.0,
        py::arg("max_planes") = RegionOptions{}.max_planes, py::arg("bounds") = py::none(),
        py::arg("keep_points") = py::none(), py::arg("keep_radii") = py::none(),
        R"(The free region around a seed segment in a point cloud.

cloud: (N, 3) points; segment: [[x1, y1, z1], [x2, y2, z2]]; box: (a, b, c) local box; method:
ellipsoid | box; resolution: surface sampling of the cloud (planes shifted by resolution/sqrt 2
+ margin); bounds: [xmin, ymin, zmin, xmax, ymax, zmax]; keep_points (K, 3) / keep_radii: the
link's present shape kept inside. Returns a FreeRegion (A, b, vertices, volume, center, status).)");
  m.def("sample_boxes", &SampleBoxes, py::arg("boxes"), py::arg("resolution") = 0.05,
        "Surface samples (N, 3) of box obstacles: dicts {center, half_extents | size, yaw}.");
}

}  // namespace spatialchain::python
