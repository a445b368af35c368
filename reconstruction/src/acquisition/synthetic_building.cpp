// The default synthetic building: a 20 m hallway with three rooms to the north and two to the
// south, doors, furniture, floor and ceiling. Dimensions are typical of an institute floor, so the
// LMS200 ranges and the mirror's field of view are exercised as on a real acquisition.
#include <vector>

#include "fog/reconstruction/synthetic_scene.hpp"

namespace fog::reconstruction {
namespace {

constexpr double kLengthM = 20.0;
constexpr double kHallHalfWidthM = 1.2;
constexpr double kOuterHalfWidthM = 6.0;
constexpr double kCeilingM = 2.6;
constexpr double kDoorWidthM = 1.0;
constexpr double kDoorHeightM = 2.1;

class Builder {
 public:
  explicit Builder(SyntheticScene& s) : s_(s) {}

  int material(const std::string& name, const std::string& pattern, std::array<uint8_t, 3> a, std::array<uint8_t, 3> b,
               double scale_m) {
    s_.materials.push_back({name, pattern, a, b, scale_m});
    return static_cast<int>(s_.materials.size()) - 1;
  }
  void quad(const Vec3& o, const Vec3& u, const Vec3& v, int m) { s_.quads.push_back({o, u, v, m}); }

  // A vertical wall from (x0, y0) to (x1, y1) between heights z0 and z1.
  void wall(double x0, double y0, double x1, double y1, double z0, double z1, int m) {
    quad({x0, y0, z0}, {x1 - x0, y1 - y0, 0}, {0, 0, z1 - z0}, m);
  }
  // A full-height wall with door openings centred at `doors` (distances along the wall).
  void wall_with_doors(double x0, double y0, double x1, double y1, std::vector<double> doors, int m) {
    Vec2 a(x0, y0), b(x1, y1);
    double length = (b - a).norm();
    Vec2 dir = (b - a) / length;
    double at = 0;
    for (double d : doors) {
      double open0 = d - kDoorWidthM / 2, open1 = d + kDoorWidthM / 2;
      Vec2 p0 = a + dir * at, p1 = a + dir * open0, p2 = a + dir * open1;
      wall(p0.x(), p0.y(), p1.x(), p1.y(), 0, kCeilingM, m);
      wall(p1.x(), p1.y(), p2.x(), p2.y(), kDoorHeightM, kCeilingM, m);  // lintel
      at = open1;
    }
    Vec2 p0 = a + dir * at;
    wall(p0.x(), p0.y(), b.x(), b.y(), 0, kCeilingM, m);
  }
  // An axis-aligned box; `bottom` false leaves out the face resting on the floor.
  void box(Vec3 lo, Vec3 hi, int m, bool bottom = false) {
    Vec3 d = hi - lo;
    quad(lo, {d.x(), 0, 0}, {0, 0, d.z()}, m);                        // y = lo
    quad({lo.x(), hi.y(), lo.z()}, {d.x(), 0, 0}, {0, 0, d.z()}, m);  // y = hi
    quad(lo, {0, d.y(), 0}, {0, 0, d.z()}, m);                        // x = lo
    quad({hi.x(), lo.y(), lo.z()}, {0, d.y(), 0}, {0, 0, d.z()}, m);  // x = hi
    quad({lo.x(), lo.y(), hi.z()}, {d.x(), 0, 0}, {0, d.y(), 0}, m);  // top
    if (bottom) quad(lo, {d.x(), 0, 0}, {0, d.y(), 0}, m);
  }
  void table(double cx, double cy, double w, double d, int top, int legs) {
    constexpr double kHeight = 0.74, kTop = 0.04, kLeg = 0.05;
    box({cx - w / 2, cy - d / 2, kHeight - kTop}, {cx + w / 2, cy + d / 2, kHeight}, top, true);
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        double lx = cx + sx * (w / 2 - kLeg), ly = cy + sy * (d / 2 - kLeg);
        box({lx - kLeg / 2, ly - kLeg / 2, 0}, {lx + kLeg / 2, ly + kLeg / 2, kHeight - kTop}, legs);
      }
    }
  }
  // A picture hung 2 cm in front of a wall at constant y (facing +y when `north_facing`).
  void picture_on_y_wall(double x0, double x1, double y, double z0, double z1, int m) { wall(x0, y, x1, y, z0, z1, m); }

 private:
  SyntheticScene& s_;
};

}  // namespace

SyntheticScene make_synthetic_building() {
  SyntheticScene scene;
  Builder b(scene);
  int hall = b.material("hallway wall", "noise", {214, 204, 180}, {150, 136, 110}, 0.6);
  int room_a = b.material("room A wall", "stripes", {190, 210, 230}, {150, 170, 205}, 0.3);
  int room_b = b.material("room B wall", "bricks", {170, 80, 60}, {215, 210, 200}, 0.5);
  int room_c = b.material("room C wall", "noise", {120, 170, 120}, {60, 110, 70}, 0.4);
  int room_d = b.material("room D wall", "checker", {230, 220, 140}, {190, 160, 90}, 0.4);
  int room_e = b.material("room E wall", "noise", {200, 160, 200}, {120, 80, 140}, 0.5);
  int floor = b.material("floor tiles", "checker", {180, 180, 175}, {90, 95, 100}, 0.5);
  int ceiling = b.material("ceiling panels", "checker", {240, 240, 235}, {210, 210, 205}, 0.6);
  int wood = b.material("wood", "stripes", {150, 100, 55}, {120, 75, 40}, 0.05);
  int metal = b.material("metal", "plain", {90, 90, 95}, {90, 90, 95}, 1.0);
  int cupboard = b.material("cupboard", "stripes", {230, 230, 225}, {170, 170, 165}, 0.5);
  int poster = b.material("poster", "noise", {240, 60, 40}, {30, 60, 200}, 0.15);

  const double h = kHallHalfWidthM, w = kOuterHalfWidthM, L = kLengthM;
  // Hallway walls with the doors of the rooms.
  b.wall_with_doors(0, h, L, h, {3.5, 10.5, 17.0}, hall);
  b.wall_with_doors(0, -h, L, -h, {5.0, 15.0}, hall);
  // The rooms' side of those walls carries the rooms' colours 1 cm behind (walls are 1 cm thick).
  constexpr double kT = 0.01;
  b.wall_with_doors(0, h + kT, 7, h + kT, {3.5}, room_a);
  b.wall_with_doors(7, h + kT, 14, h + kT, {3.5}, room_b);
  b.wall_with_doors(14, h + kT, L, h + kT, {3.0}, room_c);
  b.wall_with_doors(0, -h - kT, 10, -h - kT, {5.0}, room_d);
  b.wall_with_doors(10, -h - kT, L, -h - kT, {5.0}, room_e);
  // Outer walls and partitions.
  b.wall(0, h, 0, w, 0, kCeilingM, room_a);
  b.wall(0, w, 7, w, 0, kCeilingM, room_a);
  b.wall(7, h, 7, w, 0, kCeilingM, room_a);
  b.wall(7 + kT, h, 7 + kT, w, 0, kCeilingM, room_b);
  b.wall(7, w, 14, w, 0, kCeilingM, room_b);
  b.wall(14, h, 14, w, 0, kCeilingM, room_b);
  b.wall(14 + kT, h, 14 + kT, w, 0, kCeilingM, room_c);
  b.wall(14, w, L, w, 0, kCeilingM, room_c);
  b.wall(L, h, L, w, 0, kCeilingM, room_c);
  b.wall(0, -w, 0, -h, 0, kCeilingM, room_d);
  b.wall(0, -w, 10, -w, 0, kCeilingM, room_d);
  b.wall(10, -w, 10, -h, 0, kCeilingM, room_d);
  b.wall(10 + kT, -w, 10 + kT, -h, 0, kCeilingM, room_e);
  b.wall(10, -w, L, -w, 0, kCeilingM, room_e);
  b.wall(L, -w, L, -h, 0, kCeilingM, room_e);
  b.wall(0, -h, 0, h, 0, kCeilingM, hall);  // hallway ends
  b.wall(L, -h, L, h, 0, kCeilingM, hall);
  // Floor and ceiling over the whole floor plan, in strips so no quad is huge.
  for (double x = 0; x < L; x += 5) {
    b.quad({x, -w, 0}, {5, 0, 0}, {0, 2 * w, 0}, floor);
    b.quad({x, -w, kCeilingM}, {5, 0, 0}, {0, 2 * w, 0}, ceiling);
  }
  // Furniture: room A (meeting table, cupboards), room B (desks), room D (tables, shelf), room E
  // (a pillar and cupboards), hallway (posters, a bench).
  b.table(3.5, 3.8, 2.0, 1.0, wood, metal);
  b.box({0.05, 4.5, 0}, {0.55, 5.9, 1.9}, cupboard);
  b.box({6.3, 4.8, 0}, {6.95, 5.95, 1.2}, cupboard);
  b.table(9.0, 5.2, 1.4, 0.7, wood, metal);
  b.table(12.0, 5.2, 1.4, 0.7, wood, metal);
  b.box({10.0, 2.2, 0}, {10.5, 2.7, 0.45}, metal);  // a box on the floor
  b.table(17.0, 4.0, 1.6, 0.8, wood, metal);
  b.table(3.0, -4.0, 1.6, 0.8, wood, metal);
  b.table(7.0, -4.0, 1.6, 0.8, wood, metal);
  b.box({0.05, -5.95, 0}, {2.0, -5.5, 2.0}, cupboard);
  b.box({14.7, -3.9, 0}, {15.3, -3.3, 2.6}, metal);  // pillar
  b.box({18.5, -5.9, 0}, {19.9, -5.4, 1.9}, cupboard);
  b.picture_on_y_wall(1.0, 2.6, h - 0.02, 1.0, 2.0, poster);
  b.picture_on_y_wall(12.0, 13.6, -h + 0.02, 1.0, 2.0, poster);
  b.picture_on_y_wall(7.5, 9.0, h - 0.02, 1.2, 1.9, poster);
  b.box({18.0, 0.8, 0}, {19.6, 1.15, 0.45}, wood);  // hallway bench
  scene.finalize();
  return scene;
}

}  // namespace fog::reconstruction
