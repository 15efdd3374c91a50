#include "box_ray_caster.h"

#include <embree3/rtcore.h>

#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace spatialchain {
namespace {

// Two triangles per face; corner index bits: x = 1, y = 2, z = 4 (set: +half extent).
constexpr unsigned kTriangles[12][3] = {{0, 2, 6}, {0, 6, 4}, {1, 3, 7}, {1, 7, 5},
                                        {0, 1, 5}, {0, 5, 4}, {2, 3, 7}, {2, 7, 6},
                                        {0, 1, 3}, {0, 3, 2}, {4, 5, 7}, {4, 7, 6}};

bool SameBox(const WorldBox& a, const WorldBox& b) {
  return a.center == b.center && a.half_extents == b.half_extents && a.yaw == b.yaw &&
         a.velocity == b.velocity;
}

}  // namespace

struct BoxRayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  RTCGeometry mesh = nullptr;   // all boxes in one triangle mesh (primitive / 12 = box)
  std::vector<WorldBox> boxes;  // what the scene was built from
  bool moving = false;
  double time = 0.0;

  void Check(const char* what) const {
    const RTCError e = rtcGetDeviceError(device);
    if (e != RTC_ERROR_NONE) {
      throw std::runtime_error(std::string("embree: ") + what + " failed (error " +
                               std::to_string(static_cast<int>(e)) + ")");
    }
  }
  void WriteVertices(double t) {
    auto* v = static_cast<float*>(rtcGetGeometryBufferData(mesh, RTC_BUFFER_TYPE_VERTEX, 0));
    for (std::size_t b = 0; b < boxes.size(); ++b) {
      const Eigen::Matrix3d r = Eigen::AngleAxisd(boxes[b].yaw, Eigen::Vector3d::UnitZ()).matrix();
      const Eigen::Vector3d c = boxes[b].CenterAt(t);
      for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3d s((k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 1.0 : -1.0);
        const Eigen::Vector3d p = c + r * s.cwiseProduct(boxes[b].half_extents);
        for (int i = 0; i < 3; ++i) v[3 * (8 * b + k) + i] = static_cast<float>(p(i));
      }
    }
  }
  void Build(const std::vector<WorldBox>& world, double t) {
    if (scene) rtcReleaseScene(scene);
    scene = rtcNewScene(device);
    boxes = world;
    moving = false;
    for (const WorldBox& b : world) moving = moving || !b.velocity.isZero(0.0);
    rtcSetSceneFlags(
        scene, moving ? RTC_SCENE_FLAG_DYNAMIC | RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_ROBUST);
    mesh = nullptr;
    if (!world.empty()) {
      mesh = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      if (moving) rtcSetGeometryBuildQuality(mesh, RTC_BUILD_QUALITY_REFIT);
      rtcSetNewGeometryBuffer(mesh, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                              8 * world.size());
      auto* idx = static_cast<unsigned*>(
          rtcSetNewGeometryBuffer(mesh, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                  3 * sizeof(unsigned), 12 * world.size()));
      Check("buffer allocation");
      for (std::size_t b = 0; b < world.size(); ++b) {
        for (int f = 0; f < 12; ++f) {
          for (int i = 0; i < 3; ++i) idx[3 * (12 * b + f) + i] = 8 * b + kTriangles[f][i];
        }
      }
      WriteVertices(t);
      rtcCommitGeometry(mesh);
      rtcAttachGeometry(scene, mesh);
      rtcReleaseGeometry(mesh);  // the scene holds it
    }
    rtcCommitScene(scene);
    Check("scene build");
    time = t;
  }
  void Refit(double t) {
    WriteVertices(t);
    rtcUpdateGeometryBuffer(mesh, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(mesh);
    rtcCommitScene(scene);
    Check("scene refit");
    time = t;
  }
};

BoxRayCaster::BoxRayCaster() : impl_(std::make_unique<Impl>()) {
  // One thread: the simulator runs episodes in parallel itself, and builds stay reproducible.
  impl_->device = rtcNewDevice("threads=1");
  if (impl_->device == nullptr) throw std::runtime_error("embree: no device");
}

BoxRayCaster::~BoxRayCaster() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  rtcReleaseDevice(impl_->device);
}

void BoxRayCaster::Update(const std::vector<WorldBox>& world, double t) {
  bool same = impl_->scene != nullptr && world.size() == impl_->boxes.size();
  for (std::size_t i = 0; same && i < world.size(); ++i) same = SameBox(world[i], impl_->boxes[i]);
  if (!same) {
    impl_->Build(world, t);
  } else if (impl_->moving && t != impl_->time) {
    impl_->Refit(t);
  }
}

bool BoxRayCaster::Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                        double range, double* distance, int* box) const {
  if (impl_->mesh == nullptr) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(direction.x());
  rh.ray.dir_y = static_cast<float>(direction.y());
  rh.ray.dir_z = static_cast<float>(direction.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = static_cast<float>(range);
  rh.ray.time = 0.0f;
  rh.ray.mask = std::numeric_limits<unsigned>::max();
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  *distance = rh.ray.tfar;
  *box = static_cast<int>(rh.hit.primID / 12);
  return true;
}

}  // namespace spatialchain
