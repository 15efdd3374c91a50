#include "spatialchain/regions/esdf.h"

#include <dynamicEDT3D/dynamicEDT3D.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace spatialchain {
namespace {

bool Fail(std::string* why, const std::string& m) {
  if (why) *why = m;
  return false;
}

}  // namespace

bool EsdfOptions::IsValid(std::string* why) const {
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    return Fail(why, "resolution must be finite and > 0, got " + std::to_string(resolution));
  }
  if (!(max_distance >= resolution) || !std::isfinite(max_distance)) {
    return Fail(
        why, "max_distance must be finite and >= resolution, got " + std::to_string(max_distance));
  }
  if (!(sensing_radius >= 0.0) || !std::isfinite(sensing_radius)) {
    return Fail(why,
                "sensing_radius must be finite and >= 0, got " + std::to_string(sensing_radius));
  }
  if (!lower.allFinite() || !upper.allFinite()) return Fail(why, "bounds must be finite");
  const Eigen::Vector3d extent = upper - lower;
  if (!(extent.array() >= 2.0 * resolution).all()) {
    return Fail(why, "bounds must span at least two cells per axis");
  }
  if ((extent / resolution).prod() > 2e9) return Fail(why, "grid has more than 2e9 cells");
  return true;
}

struct Esdf::Impl {
  explicit Impl(const EsdfOptions& o)
      : options(o),
        max_cells(o.max_distance / o.resolution),
        edt(static_cast<int>(std::ceil(max_cells * max_cells))) {
    const Eigen::Vector3d cells = ((o.upper - o.lower) / o.resolution).array().floor();
    n = cells.cast<int>();
    edt.initializeEmpty(n.x(), n.y(), n.z(), true);
    const std::size_t total = static_cast<std::size_t>(n.x()) * n.y() * n.z();
    stamp.assign(total, 0);
    occupied.assign(total, 0);
  }

  int Index(const Eigen::Vector3i& c) const { return (c.z() * n.y() + c.y()) * n.x() + c.x(); }
  Eigen::Vector3i Cell(int index) const {
    return Eigen::Vector3i(index % n.x(), (index / n.x()) % n.y(), index / (n.x() * n.y()));
  }
  Eigen::Vector3d Centre(const Eigen::Vector3i& c) const {
    return options.lower + options.resolution * (c.cast<double>().array() + 0.5).matrix();
  }
  double Value(int x, int y, int z) const {
    return std::min(options.max_distance,
                    static_cast<double>(edt.getDistance(x, y, z)) * options.resolution);
  }

  EsdfOptions options;
  double max_cells;
  DynamicEDT3D edt;
  Eigen::Vector3i n;
  std::vector<unsigned> stamp;  // tick that last saw each cell
  std::vector<unsigned char> occupied;
  std::vector<int> occupied_list;
  unsigned tick = 0;
};

Esdf::Esdf(const EsdfOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("Esdf: " + why);
  impl_ = std::make_unique<Impl>(options);
}
Esdf::~Esdf() = default;
Esdf::Esdf(Esdf&&) noexcept = default;
Esdf& Esdf::operator=(Esdf&&) noexcept = default;

const EsdfOptions& Esdf::options() const { return impl_->options; }
Eigen::Vector3i Esdf::size() const { return impl_->n; }
int Esdf::num_occupied() const { return static_cast<int>(impl_->occupied_list.size()); }

void Esdf::Update(const Eigen::Matrix3Xd& points, const Eigen::Vector3d& sensor) {
  Impl& m = *impl_;
  const unsigned tick = ++m.tick;
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    if (!points.col(i).allFinite()) continue;
    const Eigen::Vector3d f = (points.col(i) - m.options.lower) / m.options.resolution;
    const Eigen::Vector3i c = f.array().floor().cast<int>();
    if ((c.array() < 0).any() || (c.array() >= m.n.array()).any()) continue;
    const int idx = m.Index(c);
    m.stamp[idx] = tick;
    if (!m.occupied[idx]) {
      m.occupied[idx] = 1;
      m.occupied_list.push_back(idx);
      m.edt.occupyCell(c.x(), c.y(), c.z());
    }
  }
  // Free what the sensor should see now but does not.
  const double r2 = m.options.sensing_radius * m.options.sensing_radius;
  std::size_t keep = 0;
  for (const int idx : m.occupied_list) {
    const Eigen::Vector3i c = m.Cell(idx);
    if (m.stamp[idx] != tick && (m.Centre(c) - sensor).squaredNorm() <= r2) {
      m.occupied[idx] = 0;
      m.edt.clearCell(c.x(), c.y(), c.z());
      continue;
    }
    m.occupied_list[keep++] = idx;
  }
  m.occupied_list.resize(keep);
  m.edt.update(true);
}

double Esdf::CellDistance(const Eigen::Vector3i& cell) const {
  if ((cell.array() < 0).any() || (cell.array() >= impl_->n.array()).any()) {
    throw std::invalid_argument("Esdf::CellDistance: cell outside the grid");
  }
  return impl_->Value(cell.x(), cell.y(), cell.z());
}

namespace {

// Trilinear interpolation of the cell-centre values value(x, y, z) of an n-cell grid at p.
template <class CellValue>
double Interpolate(const EsdfOptions& options, const Eigen::Vector3i& n, const Eigen::Vector3d& p,
                   Eigen::Vector3d* gradient, const CellValue& cell_value) {
  const double res = options.resolution;
  int i0[3];
  double t[3];
  bool clamped[3];
  for (int a = 0; a < 3; ++a) {
    const double top = n[a] - 1;
    double f = (p[a] - options.lower[a]) / res - 0.5;
    clamped[a] = !(f > 0.0 && f < top);
    f = std::clamp(std::isfinite(f) ? f : 0.0, 0.0, top);
    i0[a] = std::min(static_cast<int>(std::floor(f)), n[a] - 2);
    t[a] = f - i0[a];
  }
  double v[2][2][2];
  for (int dx = 0; dx < 2; ++dx) {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dz = 0; dz < 2; ++dz) v[dx][dy][dz] = cell_value(i0[0] + dx, i0[1] + dy, i0[2] + dz);
    }
  }
  // Along z, then y, then x.
  double vyz[2][2], vz[2];
  for (int dx = 0; dx < 2; ++dx) {
    for (int dy = 0; dy < 2; ++dy)
      vyz[dx][dy] = v[dx][dy][0] + t[2] * (v[dx][dy][1] - v[dx][dy][0]);
    vz[dx] = vyz[dx][0] + t[1] * (vyz[dx][1] - vyz[dx][0]);
  }
  const double value = vz[0] + t[0] * (vz[1] - vz[0]);
  if (gradient) {
    auto lerp2 = [&](double a00, double a01, double a10, double a11, double s, double u) {
      return (1 - s) * ((1 - u) * a00 + u * a01) + s * ((1 - u) * a10 + u * a11);
    };
    double gx = 0, gy = 0, gz = 0;
    // d/dt_x: difference of the two x faces, each bilinear in (t_y, t_z).
    gx = lerp2(v[1][0][0], v[1][0][1], v[1][1][0], v[1][1][1], t[1], t[2]) -
         lerp2(v[0][0][0], v[0][0][1], v[0][1][0], v[0][1][1], t[1], t[2]);
    gy = lerp2(v[0][1][0], v[0][1][1], v[1][1][0], v[1][1][1], t[0], t[2]) -
         lerp2(v[0][0][0], v[0][0][1], v[1][0][0], v[1][0][1], t[0], t[2]);
    gz = lerp2(v[0][0][1], v[0][1][1], v[1][0][1], v[1][1][1], t[0], t[1]) -
         lerp2(v[0][0][0], v[0][1][0], v[1][0][0], v[1][1][0], t[0], t[1]);
    *gradient =
        Eigen::Vector3d(clamped[0] ? 0.0 : gx, clamped[1] ? 0.0 : gy, clamped[2] ? 0.0 : gz) / res;
  }
  return value;
}

}  // namespace

double Esdf::Distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  const Impl& m = *impl_;
  return Interpolate(m.options, m.n, p, gradient,
                     [&m](int x, int y, int z) { return m.Value(x, y, z); });
}

std::shared_ptr<const EsdfSnapshot> Esdf::Snapshot() const {
  const Impl& m = *impl_;
  std::vector<double> values(static_cast<std::size_t>(m.n.x()) * m.n.y() * m.n.z());
  for (int z = 0; z < m.n.z(); ++z) {
    for (int y = 0; y < m.n.y(); ++y) {
      for (int x = 0; x < m.n.x(); ++x) values[m.Index(Eigen::Vector3i(x, y, z))] = m.Value(x, y, z);
    }
  }
  return std::shared_ptr<const EsdfSnapshot>(new EsdfSnapshot(m.options, m.n, std::move(values)));
}

EsdfSnapshot::EsdfSnapshot(const EsdfOptions& options, const Eigen::Vector3i& n,
                           std::vector<double> values)
    : options_(options), n_(n), values_(std::move(values)) {}

double EsdfSnapshot::Distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  return Interpolate(options_, n_, p, gradient, [this](int x, int y, int z) {
    return values_[static_cast<std::size_t>((z * n_.y() + y) * n_.x() + x)];
  });
}

}  // namespace spatialchain
