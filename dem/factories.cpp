#include "factories.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace dibble::dem {

double RadiusDistribution::mean_volume() const {
  if (psd) return psd->mean_volume();
  // E[4/3 pi r^3] for r uniform in [a, b] = pi (b^4 - a^4) / (3 (b - a)).
  if (r_max == r_min) return 4.0 / 3.0 * M_PI * r_min * r_min * r_min;
  return M_PI * (std::pow(r_max, 4) - std::pow(r_min, 4)) / (3.0 * (r_max - r_min));
}

Factory::Factory(FactorySpec s) : s_(std::move(s)), rng_(s_.seed) { next_time_ = s_.start; }

// Simple-cubic lattice anchored at the origin: centres at integer multiples of the spacing that lie
// inside the region (the convention of LIGGGHTS' `lattice sc` + `create_atoms region`, so both codes
// start from identical positions).
long Factory::lattice(System& sys) {
  const double a = s_.spacing > 0 ? s_.spacing : 2.0 * s_.radius.r_max;
  const double rho = sys.model().materials()[s_.material].density;
  long n = 0;
  auto first = [&](double lo) { return static_cast<long>(std::ceil(lo / a - 1e-9)); };
  auto last = [&](double hi) { return static_cast<long>(std::floor(hi / a + 1e-9)); };
  for (long k = first(s_.lo.z()); k <= last(s_.hi.z()); ++k)
    for (long j = first(s_.lo.y()); j <= last(s_.hi.y()); ++j)
      for (long i = first(s_.lo.x()); i <= last(s_.hi.x()); ++i) {
        const double r = s_.radius.sample(rng_);
        sys.particles().add(Vec3(i * a, j * a, k * a), s_.velocity, r, s_.material, rho);
        inserted_mass_ += sys.particles().m.back();
        if (s_.radius.psd) report_.add(*s_.radius.psd, 2 * r, sys.particles().m.back());
        ++n;
      }
  return n;
}

// Random sequential insertion in the region with overlap checks against the particles already
// there (a cell hash of the region), until target_count or target_mass is reached or the region is
// full (too many consecutive failed attempts).
long Factory::random(System& sys, long target_count, double target_mass) {
  Particles& p = sys.particles();
  const double rho = sys.model().materials()[s_.material].density;
  const double rmax_all = [&] {
    double m = s_.radius.r_max;
    for (double r : p.r) m = std::max(m, r);
    return m;
  }();
  const double h = 2.0 * rmax_all;
  const Vec3 lo = s_.lo - Vec3::Constant(h), hi = s_.hi + Vec3::Constant(h);
  const int nx = std::max(1, int(std::ceil((hi.x() - lo.x()) / h)));
  const int ny = std::max(1, int(std::ceil((hi.y() - lo.y()) / h)));
  const int nz = std::max(1, int(std::ceil((hi.z() - lo.z()) / h)));
  if (double(nx) * ny * nz > 5e7) throw std::invalid_argument("factory '" + s_.name + "': region too large for its radius");
  std::vector<std::vector<uint32_t>> cells(size_t(nx) * ny * nz);
  auto cell = [&](const Vec3& x, int& ix, int& iy, int& iz) {
    ix = std::clamp(int((x.x() - lo.x()) / h), 0, nx - 1);
    iy = std::clamp(int((x.y() - lo.y()) / h), 0, ny - 1);
    iz = std::clamp(int((x.z() - lo.z()) / h), 0, nz - 1);
  };
  auto add_to_hash = [&](uint32_t i) {
    int ix, iy, iz;
    cell(p.x[i], ix, iy, iz);
    cells[(size_t(iz) * ny + iy) * nx + ix].push_back(i);
  };
  for (uint32_t i = 0; i < p.size(); ++i)
    if ((p.x[i].array() >= lo.array()).all() && (p.x[i].array() <= hi.array()).all()) add_to_hash(i);
  // Mesh triangles near the region: no particle is placed overlapping one (a blade or a funnel
  // inside the fill region would otherwise fling particles out).
  struct NearTri {
    Vec3 a, b, c, centroid;
    double radius;
  };
  std::vector<NearTri> tris;
  for (const MeshBody& body : sys.mesh_bodies()) {
    if (!body.contacts()) continue;  // the soil fills through it (an idle planter)
    const auto& W = body.world_vertices();
    for (size_t t = 0; t < body.triangles(); ++t) {
      const Vec3& ct = body.world_centroid(t);
      const double rb = body.bounding_radius(t);
      if ((ct.array() + rb >= lo.array()).all() && (ct.array() - rb <= hi.array()).all()) {
        const auto& tri = body.mesh().tris[t];
        tris.push_back({W[tri[0]], W[tri[1]], W[tri[2]], ct, rb});
      }
    }
  }
  auto clear_of_meshes = [&](const Vec3& c, double r) {
    for (const NearTri& t : tris) {
      const double reach = r + t.radius;
      if ((c - t.centroid).squaredNorm() >= reach * reach) continue;
      if (closest_on_triangle(c, t.a, t.b, t.c).dist2 < r * r) return false;
    }
    return true;
  };

  long n = 0;
  double mass = 0;
  int misses = 0;
  const int max_misses = 2000;
  // With a size distribution the drawn size is kept until it is placed: redrawing after a miss
  // would favour the small sizes that fit more easily, and the inserted mass fractions would
  // drift from the target as the region fills.
  const bool keep_size = s_.radius.psd != nullptr;
  double r = 0;
  bool need_size = true;
  while ((target_count <= 0 || n < target_count) && (target_mass <= 0 || mass < target_mass)) {
    if (need_size || !keep_size) r = s_.radius.sample(rng_);
    need_size = false;
    const Vec3 ext = s_.hi - s_.lo - Vec3::Constant(2 * r);
    if ((ext.array() < 0).any())
      throw std::invalid_argument("factory '" + s_.name + "': region smaller than a particle");
    const Vec3 c = s_.lo + Vec3::Constant(r) +
                   Vec3(rng_.uniform() * ext.x(), rng_.uniform() * ext.y(), rng_.uniform() * ext.z());
    int ix, iy, iz;
    cell(c, ix, iy, iz);
    bool free = true;
    for (int z = std::max(0, iz - 1); free && z <= std::min(nz - 1, iz + 1); ++z)
      for (int y = std::max(0, iy - 1); free && y <= std::min(ny - 1, iy + 1); ++y)
        for (int x = std::max(0, ix - 1); free && x <= std::min(nx - 1, ix + 1); ++x)
          for (uint32_t j : cells[(size_t(z) * ny + y) * nx + x]) {
            const double rs = r + p.r[j];
            if ((p.x[j] - c).squaredNorm() < rs * rs) {
              free = false;
              break;
            }
          }
    if (free) free = clear_of_meshes(c, r);
    if (!free) {
      if (++misses >= max_misses) break;
      continue;
    }
    misses = 0;
    need_size = true;
    const size_t k = p.add(c, s_.velocity, r, s_.material, rho);
    add_to_hash(static_cast<uint32_t>(k));
    mass += p.m[k];
    if (keep_size) report_.add(*s_.radius.psd, 2 * r, p.m[k]);
    ++n;
  }
  inserted_mass_ += mass;
  return n;
}

double estimated_particles(const FactorySpec& s, double density) {
  const Vec3 e = s.hi - s.lo;
  if (s.type == "lattice") {  // the points of lattice() (integer multiples of the spacing in the region)
    const double sp = s.spacing > 0 ? s.spacing : 2 * s.radius.r_max;
    double n = 1;
    for (int k = 0; k < 3; ++k) n *= std::max(0.0, std::floor(s.hi[k] / sp) - std::ceil(s.lo[k] / sp) + 1);
    return n;
  }
  if (s.type == "fill") return s.count > 0 ? static_cast<double>(s.count) : s.packing_fraction * e.prod() / s.radius.mean_volume();
  if (s.type == "pour") return s.mass_rate * std::max(0.0, s.end - s.start) / (density * s.radius.mean_volume());
  return 0;
}

long Factory::insert(System& sys) {
  if (done_) return 0;
  long n = 0;
  if (s_.type == "lattice") {
    n = lattice(sys);
    done_ = true;
  } else if (s_.type == "fill") {
    long target = s_.count;
    if (target <= 0) {
      const Vec3 e = s_.hi - s_.lo;
      target = static_cast<long>(s_.packing_fraction * e.prod() / s_.radius.mean_volume());
    }
    n = random(sys, target, 0);
    failed_ = target - n;
    done_ = true;
  } else if (s_.type == "pour") {
    const double t = sys.time();
    if (t + 1e-12 < next_time_) return 0;
    const double due = s_.mass_rate * (std::min(t, s_.end) - s_.start) - inserted_mass_;
    if (due > 0) {
      const double before = inserted_mass_;
      n = random(sys, 0, due);
      if (inserted_mass_ - before < 0.5 * due && n == 0) ++failed_;
    }
    next_time_ += s_.interval;
    if (t >= s_.end) done_ = true;
  } else {
    throw std::invalid_argument("unknown factory type '" + s_.type + "'");
  }
  inserted_ += n;
  if (n) sys.invalidate();
  return n;
}

}  // namespace dibble::dem
