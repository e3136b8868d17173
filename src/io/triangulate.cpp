// io/triangulate.cpp: polygon triangulation, ear clipping in the plane of
// the Newell normal.
//
// The contract (triangulate.h) is that a k-gon always yields exactly k-2
// triangles with the polygon's winding, so every stage below emits one
// triangle and removes one vertex; the fallbacks only change WHICH vertex is
// clipped when no proper ear exists (degenerate or self-intersecting input),
// never whether one is clipped. That bounds the loop at k-3 iterations.
#include "io/triangulate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace litbake {
namespace {

struct Vec3d {
  double x, y, z;
};

Vec3d sub(Vec3d a, Vec3d b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3d cross(Vec3d a, Vec3d b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double dot(Vec3d a, Vec3d b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

Vec3d load(const float* positions, std::uint32_t index) {
  const float* p = positions + 3 * std::size_t(index);
  return {p[0], p[1], p[2]};
}

// Newell's normal, summed relative to the first vertex: far-from-origin
// meshes (UTM terrain at 4.7e6) would otherwise lose the polygon's area to
// cancellation in (y_i - y_j)(z_i + z_j).
Vec3d newell_normal(const float* positions, const std::uint32_t* polygon, std::size_t count) {
  const Vec3d origin = load(positions, polygon[0]);
  Vec3d n{0, 0, 0};
  Vec3d prev = sub(load(positions, polygon[count - 1]), origin);
  for (std::size_t i = 0; i < count; ++i) {
    const Vec3d cur = sub(load(positions, polygon[i]), origin);
    n.x += (prev.y - cur.y) * (prev.z + cur.z);
    n.y += (prev.z - cur.z) * (prev.x + cur.x);
    n.z += (prev.x - cur.x) * (prev.y + cur.y);
    prev = cur;
  }
  return n;
}

void push(std::vector<std::uint32_t>& out, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  out.push_back(a);
  out.push_back(b);
  out.push_back(c);
}

void fan(const std::uint32_t* polygon, std::size_t count, std::vector<std::uint32_t>& out) {
  for (std::size_t i = 1; i + 1 < count; ++i) push(out, polygon[0], polygon[i], polygon[i + 1]);
}

// A concave quad has exactly one diagonal inside it; the split along the other
// one gives a triangle facing against the polygon normal. Convex quads keep
// the 0-2 split (what a fan gives), so results match other tools where
// nothing is at stake.
void triangulate_quad(const float* positions, const std::uint32_t* q, const Vec3d& n,
                      std::vector<std::uint32_t>& out) {
  const Vec3d p0 = load(positions, q[0]), p1 = load(positions, q[1]);
  const Vec3d p2 = load(positions, q[2]), p3 = load(positions, q[3]);
  const double a1 = dot(cross(sub(p1, p0), sub(p2, p0)), n);
  const double a2 = dot(cross(sub(p2, p0), sub(p3, p0)), n);
  const double b1 = dot(cross(sub(p2, p1), sub(p3, p1)), n);
  const double b2 = dot(cross(sub(p3, p1), sub(p0, p1)), n);
  const double score_a = std::min(a1, a2), score_b = std::min(b1, b2);
  if (score_a > 0 || !(score_b > score_a)) {
    push(out, q[0], q[1], q[2]);
    push(out, q[0], q[2], q[3]);
  } else {
    push(out, q[1], q[2], q[3]);
    push(out, q[1], q[3], q[0]);
  }
}

// Steps (a candidate ear looked at, a vertex tested against an ear) allowed
// per corner of a polygon, so that a file's triangulation costs at most a
// fixed multiple of its size (a few nanoseconds a step). Simple polygons take
// a few hundred: 773 a corner for a 5,000-gon with 2,500 reflex vertices, 361
// for a 12,000-vertex spiral band, 596 for assimp's box_longline.obj; random
// self-intersecting ones take tens of thousands, and become a fan past this.
constexpr std::size_t kWorkPerCorner = 1024;

class EarClipper {
 public:
  EarClipper(const float* positions, const std::uint32_t* polygon, std::size_t count, const Vec3d& n)
      : polygon_(polygon), n_(count), x_(count), y_(count), prev_(count), next_(count) {
    // Orthonormal (u, v) with u x v = n / |n|: the polygon then has positive
    // signed area in 2-D, so "counter-clockwise" means "same winding as the
    // polygon" and a convex ear has a positive cross product.
    const double len = std::sqrt(dot(n, n));
    const Vec3d nn{n.x / len, n.y / len, n.z / len};
    const double ax = std::fabs(nn.x), ay = std::fabs(nn.y), az = std::fabs(nn.z);
    const Vec3d helper = (ax <= ay && ax <= az) ? Vec3d{1, 0, 0} : (ay <= az ? Vec3d{0, 1, 0} : Vec3d{0, 0, 1});
    Vec3d u = cross(nn, helper);
    const double ulen = std::sqrt(dot(u, u));
    u = {u.x / ulen, u.y / ulen, u.z / ulen};
    const Vec3d v = cross(nn, u);
    const Vec3d origin = load(positions, polygon[0]);
    for (std::size_t i = 0; i < count; ++i) {
      const Vec3d p = sub(load(positions, polygon[i]), origin);
      x_[i] = dot(p, u);
      y_[i] = dot(p, v);
      prev_[i] = i == 0 ? count - 1 : i - 1;
      next_[i] = i + 1 == count ? 0 : i + 1;
    }
    index_by_z_order();
  }

  void run(std::vector<std::uint32_t>& out) {
    std::size_t remaining = n_;
    std::size_t cursor = 0;
    while (remaining > 3) {
      if (work_ > kWorkPerCorner * n_) {
        // Ear search can cost O(k^3) on adversarial shapes (random
        // self-intersecting polygons); past the budget, the rest becomes a
        // fan so that the call always returns promptly with k-2 triangles.
        for (std::size_t i = next_[cursor]; next_[i] != cursor; i = next_[i])
          push(out, polygon_[cursor], polygon_[i], polygon_[next_[i]]);
        return;
      }
      const std::size_t ear = choose(cursor, remaining);
      const std::size_t a = prev_[ear], c = next_[ear];
      push(out, polygon_[a], polygon_[ear], polygon_[c]);
      next_[a] = c;
      prev_[c] = a;
      unlink_z(ear);
      --remaining;
      // Resume at the previous vertex: clipping changed only a's and c's
      // angles, so the next ear is most likely there (keeps convex input O(k)).
      cursor = a;
    }
    push(out, polygon_[prev_[cursor]], polygon_[cursor], polygon_[next_[cursor]]);
  }

 private:
  double area2(std::size_t a, std::size_t b, std::size_t c) const {
    return (x_[b] - x_[a]) * (y_[c] - y_[a]) - (y_[b] - y_[a]) * (x_[c] - x_[a]);
  }
  bool same_point(std::size_t a, std::size_t b) const { return x_[a] == x_[b] && y_[a] == y_[b]; }

  // The vertices in z-order (a Morton code of their position quantized over
  // the polygon's bounding box), as a doubly linked list: the vertices inside
  // a triangle's bounding box have codes between its corners' lowest and
  // highest, so the ear test walks only that stretch of the list instead of
  // the whole polygon (the z-order curve hashing of Mapbox's earcut).
  // Quantizing is monotonic in x and y, so no vertex in the box is missed.
  static std::uint32_t spread(std::uint32_t v) {  // 16 bits to the even bits of 32
    v = (v | (v << 8)) & 0x00ff00ffu;
    v = (v | (v << 4)) & 0x0f0f0f0fu;
    v = (v | (v << 2)) & 0x33333333u;
    return (v | (v << 1)) & 0x55555555u;
  }
  std::uint32_t z_code(double x, double y) const {
    const auto cell = [](double t) { return std::uint32_t(std::clamp(t, 0.0, 65535.0)); };
    return spread(cell((x - min_x_) * scale_)) | (spread(cell((y - min_y_) * scale_)) << 1);
  }
  void index_by_z_order() {
    min_x_ = *std::min_element(x_.begin(), x_.end());
    min_y_ = *std::min_element(y_.begin(), y_.end());
    const double extent = std::max(*std::max_element(x_.begin(), x_.end()) - min_x_,
                                   *std::max_element(y_.begin(), y_.end()) - min_y_);
    scale_ = extent > 0 && std::isfinite(extent) ? 65535.0 / extent : 0.0;
    z_.resize(n_);
    for (std::size_t i = 0; i < n_; ++i) z_[i] = z_code(x_[i], y_[i]);
    std::vector<std::size_t> order(n_);
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return z_[a] < z_[b]; });
    prev_z_.assign(n_, kNone);
    next_z_.assign(n_, kNone);
    for (std::size_t i = 1; i < n_; ++i) {
      next_z_[order[i - 1]] = order[i];
      prev_z_[order[i]] = order[i - 1];
    }
  }
  void unlink_z(std::size_t i) {
    if (prev_z_[i] != kNone) next_z_[prev_z_[i]] = next_z_[i];
    if (next_z_[i] != kNone) prev_z_[next_z_[i]] = prev_z_[i];
  }

  // Whether remaining vertex p (not a corner) lies inside or on triangle
  // (a, b, c). Only reflex (or flat) vertices can be inside an ear of a
  // simple polygon, so only those count. Vertices at the same point as a
  // corner do not count: they are the other end of a bridge edge (a polygon
  // with a hole cut open, like assimp's concave_polygon.obj) or plain
  // duplicates.
  bool blocks(std::size_t a, std::size_t b, std::size_t c, std::size_t p) const {
    if (p == a || p == b || p == c) return false;
    if (area2(prev_[p], p, next_[p]) > 0) return false;
    if (same_point(p, a) || same_point(p, b) || same_point(p, c)) return false;
    return area2(a, b, p) >= 0 && area2(b, c, p) >= 0 && area2(c, a, p) >= 0;
  }

  // No other remaining vertex lies inside or on triangle (a, b, c): the
  // vertices of the z-order list between the codes of the triangle's
  // bounding box corners, inside that box, are tested.
  bool empty(std::size_t a, std::size_t b, std::size_t c) {
    const double lo_x = std::min({x_[a], x_[b], x_[c]}), hi_x = std::max({x_[a], x_[b], x_[c]});
    const double lo_y = std::min({y_[a], y_[b], y_[c]}), hi_y = std::max({y_[a], y_[b], y_[c]});
    const std::uint32_t lo = z_code(lo_x, lo_y), hi = z_code(hi_x, hi_y);
    const auto inside_box = [&](std::size_t p) {
      return x_[p] >= lo_x && x_[p] <= hi_x && y_[p] >= lo_y && y_[p] <= hi_y;
    };
    for (std::size_t p = next_z_[b]; p != kNone && z_[p] <= hi; p = next_z_[p]) {
      ++work_;
      if (inside_box(p) && blocks(a, b, c, p)) return false;
    }
    for (std::size_t p = prev_z_[b]; p != kNone && z_[p] >= lo; p = prev_z_[p]) {
      ++work_;
      if (inside_box(p) && blocks(a, b, c, p)) return false;
    }
    return true;
  }

  // Picks the vertex to clip, best kind first:
  //  1. a proper ear (strictly convex, empty), or a vertex at the same point as
  //     a neighbour (removing it leaves the polygon's shape unchanged);
  //  2. an empty flat ear (zero-area triangle on a straight run or spike);
  //  3. any convex-or-flat vertex (overlaps something, but not reversed);
  //  4. the least reflex vertex (only self-intersecting input gets here).
  std::size_t choose(std::size_t cursor, std::size_t remaining) {
    std::size_t flat_empty = n_, convex = n_, least_reflex = cursor;
    double best_area = -std::numeric_limits<double>::infinity();
    std::size_t i = cursor;
    for (std::size_t step = 0; step < remaining; ++step, i = next_[i]) {
      ++work_;
      const std::size_t a = prev_[i], c = next_[i];
      if (same_point(i, a) || same_point(i, c)) return i;
      const double area = area2(a, i, c);
      if (area > 0) {
        if (empty(a, i, c)) return i;
        if (convex == n_) convex = i;
      } else if (area == 0) {
        if (flat_empty == n_ && empty(a, i, c)) flat_empty = i;
        if (convex == n_) convex = i;
      }
      if (area > best_area) {
        best_area = area;
        least_reflex = i;
      }
    }
    if (flat_empty != n_) return flat_empty;
    if (convex != n_) return convex;
    return least_reflex;
  }

  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

  const std::uint32_t* polygon_;
  std::size_t n_;
  std::size_t work_ = 0;
  std::vector<double> x_, y_;
  std::vector<std::size_t> prev_, next_;
  double min_x_ = 0, min_y_ = 0, scale_ = 0;
  std::vector<std::uint32_t> z_;
  std::vector<std::size_t> prev_z_, next_z_;
};

}  // namespace

void triangulate_polygon(const float* positions, const std::uint32_t* polygon, std::size_t count,
                         std::vector<std::uint32_t>& out) {
  if (count < 3) return;
  if (count == 3) {
    push(out, polygon[0], polygon[1], polygon[2]);
    return;
  }
  const Vec3d n = newell_normal(positions, polygon, count);
  const double len2 = dot(n, n);
  // Zero (all points collinear or coincident, or a symmetric bow-tie) or a
  // non-finite normal gives no plane to work in; a fan keeps every triangle.
  if (!(len2 > 0) || !std::isfinite(len2)) {
    fan(polygon, count, out);
    return;
  }
  if (count == 4) {
    triangulate_quad(positions, polygon, n, out);
    return;
  }
  EarClipper(positions, polygon, count, n).run(out);
}

}  // namespace litbake
