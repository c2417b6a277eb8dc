#include "mantis_sim/objects.hpp"

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>
#include <cmath>
#include <random>
#include <stdexcept>

#include "mesh_builder.hpp"

namespace mantis_sim
{
namespace
{

using detail::MeshBuilder;
using PP = MeshBuilder::ProfilePoint;

const std::vector<std::pair<std::string, uint8_t>>& class_table()
{
  static const std::vector<std::pair<std::string, uint8_t>> t = {
    {"mug", kClassMug},         {"paper_cup", kClassPaperCup},
    {"stapler", kClassStapler}, {"can", kClassCan},
    {"glass", kClassGlass},     {"bottle", kClassBottle},
    {"book", kClassBook},       {"box", kClassBox},
    {"tape_dispenser", kClassTapeDispenser}, {"phone", kClassPhone},
    {"keyboard", kClassKeyboard}, {"monitor", kClassMonitor},
    {"poster", kClassPoster},     {"checkerboard", kClassCheckerboard},
  };
  return t;
}

/// Reads object parameters with defaults and range checks naming the object.
class Params
{
public:
  explicit Params(const SceneObject& o) : o_(o) {}
  double get(const std::string& key, double dflt, double lo, double hi) const
  {
    const auto it = o_.params.find(key);
    if (it == o_.params.end()) {
      return dflt;
    }
    if (!(it->second >= lo && it->second <= hi)) {
      throw std::invalid_argument("object '" + o_.id + "' (" + o_.object_class + "): params." + key + " = " +
                                  std::to_string(it->second) + " is outside [" + std::to_string(lo) + ", " +
                                  std::to_string(hi) + "]");
    }
    return it->second;
  }
  bool flag(const std::string& key, bool dflt) const { return get(key, dflt ? 1.0 : 0.0, 0.0, 1.0) > 0.5; }
  Eigen::Vector3d color(const std::string& prefix, const Eigen::Vector3d& dflt) const
  {
    return {get(prefix + "_r", dflt.x(), 0, 1), get(prefix + "_g", dflt.y(), 0, 1), get(prefix + "_b", dflt.z(), 0, 1)};
  }

private:
  const SceneObject& o_;
};

Material mat(const Eigen::Vector3d& albedo, double specular, double shininess = 40.0)
{
  Material m;
  m.albedo = albedo;
  // Reflectance at 532 nm follows the green part of the albedo; the specular
  // fraction does not scatter diffusely back to the camera.
  m.laser_reflectance = std::clamp((0.15 * albedo.x() + 0.75 * albedo.y() + 0.1 * albedo.z()) * (1.0 - specular), 0.0, 1.0);
  m.specular = specular;
  m.shininess = shininess;
  return m;
}

cv::Scalar bgr(const Eigen::Vector3d& c)
{
  return cv::Scalar(c.z() * 255.0, c.y() * 255.0, c.x() * 255.0);
}

Texture to_texture(const cv::Mat& bgr_img)
{
  Texture t;
  t.width = bgr_img.cols;
  t.height = bgr_img.rows;
  t.rgb.resize(static_cast<size_t>(t.width) * t.height * 3);
  for (int y = 0; y < t.height; ++y) {
    for (int x = 0; x < t.width; ++x) {
      const cv::Vec3b p = bgr_img.at<cv::Vec3b>(y, x);
      uint8_t* d = &t.rgb[(static_cast<size_t>(y) * t.width + x) * 3];
      d[0] = p[2];
      d[1] = p[1];
      d[2] = p[0];
    }
  }
  return t;
}

/// Wrap-around print of a mug body: base colour, optional band, dots/stripes/logo.
Texture mug_print(const Eigen::Vector3d& base, bool band, const Eigen::Vector3d& band_color, double band_center,
                  double band_height, int print, uint32_t seed)
{
  cv::Mat img(64, 256, CV_8UC3, bgr(base));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  if (band) {
    const int y0 = static_cast<int>((1.0 - band_center - band_height / 2) * img.rows);
    const int y1 = static_cast<int>((1.0 - band_center + band_height / 2) * img.rows);
    cv::rectangle(img, cv::Point(0, y0), cv::Point(img.cols - 1, y1), bgr(band_color), cv::FILLED);
  }
  const cv::Scalar ink = bgr(Eigen::Vector3d(U(rng), U(rng), U(rng)) * 0.8);
  if (print == 1) {
    for (int i = 0; i < 40; ++i) {
      cv::circle(img, cv::Point(static_cast<int>(U(rng) * img.cols), static_cast<int>(U(rng) * img.rows)),
                 2 + static_cast<int>(U(rng) * 4), ink, cv::FILLED, cv::LINE_AA);
    }
  } else if (print == 2) {
    const int n = 6 + static_cast<int>(U(rng) * 10);
    for (int i = 0; i < n; ++i) {
      const int x = i * img.cols / n;
      cv::rectangle(img, cv::Point(x, 0), cv::Point(x + img.cols / (2 * n), img.rows - 1), ink, cv::FILLED);
    }
  } else if (print == 3) {
    // A logo on the side opposite the handle (u = 0.5 faces -x).
    const cv::Point c(img.cols / 2, img.rows / 2);
    cv::circle(img, c, 14, ink, cv::FILLED, cv::LINE_AA);
    cv::putText(img, std::string(1, static_cast<char>('A' + rng() % 26)), c + cv::Point(-7, 7),
                cv::FONT_HERSHEY_SIMPLEX, 0.7, bgr(base), 2, cv::LINE_AA);
  }
  return to_texture(img);
}

/// A picture for posters and monitor screens: mugs and/or cups on a background.
Texture picture(int kind, uint32_t seed, int w, int h)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  cv::Mat img(h, w, CV_8UC3, bgr(Eigen::Vector3d(0.5 + 0.5 * U(rng), 0.5 + 0.5 * U(rng), 0.5 + 0.5 * U(rng))));
  auto draw_mug = [&](cv::Point c, int s) {
    const cv::Scalar col = bgr(Eigen::Vector3d(U(rng), U(rng), U(rng)) * 0.9);
    cv::ellipse(img, c + cv::Point(s / 2, 0), cv::Size(s / 3, s / 3), 0, -90, 90, col, std::max(2, s / 10),
                cv::LINE_AA);
    cv::rectangle(img, c - cv::Point(s / 2, s / 2), c + cv::Point(s / 2, s / 2), col, cv::FILLED);
    cv::ellipse(img, c - cv::Point(0, s / 2), cv::Size(s / 2, s / 8), 0, 0, 360, col * 0.6, cv::FILLED, cv::LINE_AA);
  };
  auto draw_cup = [&](cv::Point c, int s) {
    const cv::Scalar col = bgr(Eigen::Vector3d(0.9, 0.9, 0.85) * (0.8 + 0.2 * U(rng)));
    std::vector<cv::Point> poly = {c + cv::Point(-s / 2, -s / 2), c + cv::Point(s / 2, -s / 2),
                                   c + cv::Point(s / 3, s / 2), c + cv::Point(-s / 3, s / 2)};
    cv::fillConvexPoly(img, poly, col, cv::LINE_AA);
    cv::rectangle(img, c + cv::Point(-s / 2 + 3, -s / 8), c + cv::Point(s / 2 - 3, s / 8),
                  bgr(Eigen::Vector3d(U(rng), U(rng), U(rng))), cv::FILLED);
  };
  if (kind == 0) {
    for (int i = 0; i < 12; ++i) {
      cv::rectangle(img, cv::Point(static_cast<int>(U(rng) * w), static_cast<int>(U(rng) * h)),
                    cv::Point(static_cast<int>(U(rng) * w), static_cast<int>(U(rng) * h)),
                    bgr(Eigen::Vector3d(U(rng), U(rng), U(rng))), cv::FILLED);
    }
  } else if (kind == 1) {
    draw_mug(cv::Point(w / 2, h / 2), std::min(w, h) / 2);
  } else if (kind == 2) {
    draw_cup(cv::Point(w / 2, h / 2), std::min(w, h) / 2);
  } else {
    for (int i = 0; i < 4; ++i) {
      const cv::Point c(w * (1 + 2 * (i % 2)) / 4, h * (1 + 2 * (i / 2)) / 4);
      if (i % 2 == 0) {
        draw_mug(c, std::min(w, h) / 4);
      } else {
        draw_cup(c, std::min(w, h) / 4);
      }
    }
  }
  return to_texture(img);
}

void build_mug(const SceneObject& o, MeshBuilder& b)
{
  const Params p(o);
  const double r0 = p.get("radius", 0.04, 0.02, 0.08);
  const double h = p.get("height", 0.095, 0.05, 0.2);
  const double taper = p.get("taper", 0.0, -0.3, 0.5);
  const double wall = p.get("wall", 0.005, 0.002, 0.012);
  const double r1 = r0 * (1.0 + taper);
  const Eigen::Vector3d col = p.color("color", {0.9, 0.9, 0.9});
  const bool band = p.flag("band", false);
  const int print = static_cast<int>(p.get("print", 0, 0, 3));
  const int tex = b.add_texture(mug_print(col, band, p.color("band", {0.1, 0.2, 0.6}), p.get("band_center", 0.6, 0, 1),
                                          p.get("band_height", 0.15, 0, 1), print, o.seed));
  const uint16_t outer = b.add_surface(mat(col, 0.25), tex);
  const uint16_t plain = b.add_surface(mat(col, 0.25));
  const uint16_t inner = b.add_surface(mat(col * 0.95, 0.25));
  const double ri0 = r0 - wall;
  const double ri1 = r1 - wall;
  b.add_lathe({PP{0, 0}, PP{r0 - 0.004, 0}, PP{r0, 0.004}, PP{r1, h}, PP{ri1, h}, PP{ri0 + (ri1 - ri0) * 0.1, 0.012},
               PP{0, 0.012}},
              {plain, plain, outer, plain, inner, inner}, 40, 0.0, h);
  if (p.flag("handle", true)) {
    const double hr = p.get("handle_radius", 0.028, 0.012, 0.06);
    const double ht = p.get("handle_thickness", 0.007, 0.003, 0.015);
    const double zc = h * 0.55;
    const double rmid = r0 + (r1 - r0) * 0.55;
    std::vector<Eigen::Vector3d> path;
    for (int i = 0; i <= 16; ++i) {
      const double a = -M_PI / 2 + M_PI * i / 16.0;
      path.emplace_back(rmid - wall + hr * 0.9 * std::cos(a) + 0.002, 0.0, zc + hr * std::sin(a));
    }
    b.add_tube(path, ht, 10, plain);
  }
}

void build_paper_cup(const SceneObject& o, MeshBuilder& b)
{
  const Params p(o);
  const double rb = p.get("radius_bottom", 0.026, 0.015, 0.05);
  const double rt = p.get("radius_top", 0.04, 0.02, 0.06);
  const double h = p.get("height", 0.095, 0.05, 0.18);
  const Eigen::Vector3d col = p.color("color", {0.95, 0.95, 0.92});
  const bool band = p.flag("band", true);
  const int tex = b.add_texture(mug_print(col, band, p.color("band", {0.6, 0.1, 0.1}), 0.5, 0.3, 0, o.seed));
  const uint16_t outer = b.add_surface(mat(col, 0.05), tex);
  const uint16_t inner = b.add_surface(mat(col * 0.97, 0.05));
  const uint16_t rim = b.add_surface(mat(col, 0.05));
  constexpr double kWall = 0.0006;  // paper thickness
  const double recess = 0.008;      // the bottom disk sits above the rolled foot
  const double rr = rb + (rt - rb) * recess / h;
  b.add_lathe({PP{rb, 0}, PP{rt, h}, PP{rt + 0.0015, h + 0.0015}, PP{rt - kWall, h}, PP{rr - kWall, recess},
               PP{0, recess}},
              {outer, rim, rim, inner, inner}, 40, 0.0, h);
  b.add_lathe({PP{0, recess - kWall}, PP{rr - kWall, recess - kWall}}, {inner}, 40, 0.0, h);
  if (p.flag("lid", false)) {
    const uint16_t lid = b.add_surface(mat({0.92, 0.92, 0.92}, 0.3));
    b.add_lathe({PP{0, h + 0.012}, PP{rt * 0.8, h + 0.012}, PP{rt + 0.003, h + 0.004}, PP{rt + 0.003, h - 0.004},
                 PP{rt - 0.001, h - 0.004}},
                {lid, lid, lid, lid}, 40, 0.0, h);
  }
}

void build_stapler(const SceneObject& o, MeshBuilder& b)
{
  const Params p(o);
  const double L = p.get("length", 0.15, 0.08, 0.3);
  const double W = p.get("width", 0.04, 0.02, 0.08);
  const double H = p.get("height", 0.05, 0.025, 0.1);
  const bool open = p.flag("open", false);
  const double ang = open ? p.get("open_angle", 0.5, 0.05, 1.6) : 0.0;
  const Eigen::Vector3d col = p.color("color", {0.1, 0.1, 0.1});
  const uint16_t body = b.add_surface(mat(col, 0.3));
  const uint16_t metal = b.add_surface(mat({0.7, 0.7, 0.72}, 0.6));
  // base plate, anvil, hinge block, top arm rotated about the rear hinge.
  b.add_aabb({-L / 2, -W / 2, 0}, {L / 2, W / 2, 0.012}, body);
  b.add_aabb({L / 2 - 0.03, -W / 2 + 0.005, 0.012}, {L / 2 - 0.005, W / 2 - 0.005, 0.015}, metal);
  b.add_aabb({-L / 2, -W / 2 + 0.003, 0.012}, {-L / 2 + 0.03, W / 2 - 0.003, H * 0.6}, body);
  const Eigen::Vector3d hinge(-L / 2 + 0.015, 0, H * 0.55);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(-ang, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const double arm_len = L * 0.95;
  const double arm_h = H - H * 0.55;
  b.add_box(hinge + R * Eigen::Vector3d(arm_len / 2 - 0.015, 0, arm_h / 2), {arm_len / 2, W / 2, arm_h / 2}, R, body);
  b.add_box(hinge + R * Eigen::Vector3d(arm_len / 2 - 0.015, 0, -0.004), {arm_len / 2 - 0.01, W / 2 - 0.006, 0.004},
            R, metal);
}

void build_lathe_object(const SceneObject& o, MeshBuilder& b)
{
  const Params p(o);
  if (o.object_class == "can") {
    const double r = p.get("radius", 0.033, 0.02, 0.05);
    const double h = p.get("height", 0.122, 0.06, 0.2);
    const Eigen::Vector3d col = p.color("color", {0.8, 0.1, 0.1});
    const int tex = b.add_texture(mug_print(col, true, {0.9, 0.9, 0.9}, 0.5, 0.2, 2, o.seed));
    const uint16_t side = b.add_surface(mat(col, 0.6), tex);
    const uint16_t top = b.add_surface(mat({0.75, 0.75, 0.78}, 0.7));
    b.add_lathe({PP{0, 0}, PP{r * 0.85, 0}, PP{r, 0.01}, PP{r, h - 0.01}, PP{r * 0.88, h}, PP{0, h}},
                {top, top, side, top, top}, 40, 0.01, h - 0.01);
  } else if (o.object_class == "glass") {
    const double r = p.get("radius", 0.035, 0.02, 0.06);
    const double h = p.get("height", 0.1, 0.05, 0.2);
    const double taper = p.get("taper", 0.1, -0.2, 0.5);
    const double r1 = r * (1 + taper);
    // Clear glass: little diffuse return for camera and laser, strongly specular.
    Material g = mat({0.75, 0.8, 0.8}, 0.9, 200.0);
    g.laser_reflectance = 0.03;
    const uint16_t s = b.add_surface(g);
    b.add_lathe({PP{0, 0}, PP{r, 0}, PP{r1, h}, PP{r1 - 0.002, h}, PP{r - 0.002, 0.008}, PP{0, 0.008}},
                {s, s, s, s, s}, 40, 0, h);
  } else {
    const double r = p.get("radius", 0.035, 0.02, 0.05);
    const double h = p.get("height", 0.2, 0.1, 0.35);
    const double rn = p.get("neck_radius", 0.013, 0.008, 0.025);
    const Eigen::Vector3d col = p.color("color", {0.2, 0.5, 0.8});
    const uint16_t body = b.add_surface(mat(col, 0.5));
    const uint16_t cap = b.add_surface(mat(p.color("cap", {0.9, 0.9, 0.9}), 0.2));
    b.add_lathe({PP{0, 0}, PP{r, 0}, PP{r, h * 0.62}, PP{rn, h * 0.85}, PP{rn, h * 0.9}}, {body, body, body, body}, 32,
                0, h);
    b.add_lathe({PP{rn, h * 0.9}, PP{rn + 0.002, h * 0.9}, PP{rn + 0.002, h}, PP{0, h}}, {cap, cap, cap}, 32, 0, h);
  }
}

void build_boxy(const SceneObject& o, MeshBuilder& b)
{
  const Params p(o);
  const std::string& c = o.object_class;
  if (c == "book" || c == "box") {
    const Eigen::Vector3d s(p.get("size_x", c == "book" ? 0.16 : 0.2, 0.03, 0.6),
                            p.get("size_y", c == "book" ? 0.24 : 0.15, 0.03, 0.6),
                            p.get("size_z", c == "book" ? 0.03 : 0.12, 0.005, 0.5));
    const uint16_t body = b.add_surface(mat(p.color("color", {0.6, 0.45, 0.3}), c == "book" ? 0.1 : 0.0));
    b.add_aabb({-s.x() / 2, -s.y() / 2, 0}, {s.x() / 2, s.y() / 2, s.z()}, body);
    if (c == "book") {
      const uint16_t pages = b.add_surface(mat({0.93, 0.92, 0.88}, 0.0));
      b.add_aabb({-s.x() / 2 + 0.004, -s.y() / 2 - 0.0005, 0.003}, {s.x() / 2 + 0.0005, s.y() / 2 + 0.0005, s.z() - 0.003},
                 pages);
    }
  } else if (c == "tape_dispenser") {
    const double L = p.get("length", 0.15, 0.08, 0.25);
    const double W = p.get("width", 0.06, 0.03, 0.1);
    const double H = p.get("height", 0.07, 0.04, 0.12);
    const uint16_t body = b.add_surface(mat(p.color("color", {0.15, 0.15, 0.15}), 0.4));
    b.add_aabb({-L / 2, -W / 2, 0}, {L / 2, W / 2, H * 0.35}, body);
    b.add_aabb({L / 2 - 0.03, -W / 2, H * 0.35}, {L / 2, W / 2, H * 0.8}, body);
    const Mesh roll = [&] {
      Mesh m;
      MeshBuilder rb(m);
      const uint16_t s = rb.add_surface(mat({0.85, 0.82, 0.7}, 0.5));
      const double rr = H * 0.4;
      rb.add_lathe({PP{rr * 0.5, -W / 2 + 0.005}, PP{rr, -W / 2 + 0.005}, PP{rr, W / 2 - 0.005}, PP{rr * 0.5, W / 2 - 0.005}},
                   {s, s, s}, 32, 0, 1);
      return m;
    }();
    b.append(roll, Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix(),
             {-L * 0.1, 0, H * 0.35 + H * 0.4});
  } else if (c == "phone") {
    const double L = p.get("length", 0.145, 0.1, 0.2);
    const double W = p.get("width", 0.07, 0.05, 0.1);
    const double T = p.get("thickness", 0.008, 0.005, 0.015);
    const uint16_t body = b.add_surface(mat(p.color("color", {0.1, 0.1, 0.12}), 0.4));
    const uint16_t screen = b.add_surface(mat({0.03, 0.03, 0.04}, 0.8, 200));
    b.add_aabb({-L / 2, -W / 2, 0}, {L / 2, W / 2, T}, body);
    b.add_quad({0, 0, T + 0.0003}, {L / 2 - 0.006, 0, 0}, {0, W / 2 - 0.004, 0}, screen);
  } else if (c == "keyboard") {
    const double L = p.get("length", 0.44, 0.25, 0.55);
    const double W = p.get("width", 0.14, 0.1, 0.2);
    const double H = p.get("height", 0.025, 0.015, 0.04);
    const Eigen::Vector3d col = p.color("color", {0.12, 0.12, 0.12});
    const uint16_t body = b.add_surface(mat(col, 0.2));
    const uint16_t key = b.add_surface(mat(col * 1.3 + Eigen::Vector3d::Constant(0.05), 0.2));
    b.add_aabb({-W / 2, -L / 2, 0}, {W / 2, L / 2, H * 0.6}, body);
    const int rows = 5;
    const int cols = 15;
    const double kw = (L - 0.02) / cols;
    const double kd = (W - 0.02) / rows;
    for (int r = 0; r < rows; ++r) {
      for (int k = 0; k < cols; ++k) {
        const double x0 = -W / 2 + 0.01 + r * kd;
        const double y0 = -L / 2 + 0.01 + k * kw;
        b.add_aabb({x0 + 0.0015, y0 + 0.0015, H * 0.6}, {x0 + kd - 0.0015, y0 + kw - 0.0015, H}, key);
      }
    }
  } else if (c == "monitor") {
    const double sw = p.get("screen_width", 0.53, 0.3, 0.8);
    const double sh = p.get("screen_height", 0.31, 0.2, 0.5);
    const double st = p.get("stand_height", 0.1, 0.03, 0.25);
    const int pic = static_cast<int>(p.get("picture", 0, 0, 3));
    const uint16_t frame = b.add_surface(mat({0.08, 0.08, 0.09}, 0.3));
    b.add_aabb({-0.1, -0.12, 0}, {0.1, 0.12, 0.015}, frame);
    b.add_aabb({-0.06, -0.03, 0.015}, {-0.035, 0.03, st + sh / 2}, frame);
    b.add_aabb({-0.035, -sw / 2 - 0.012, st}, {-0.01, sw / 2 + 0.012, st + sh + 0.024}, frame);
    const int tex = b.add_texture(picture(pic, o.seed, 320, static_cast<int>(320 * sh / sw)));
    Material screen = mat({0.8, 0.8, 0.8}, 0.3, 100);
    screen.laser_reflectance = 0.05;  // matte black panel under the picture: little laser return
    const uint16_t s = b.add_surface(screen, tex);
    b.add_quad({-0.0095, 0, st + 0.012 + sh / 2}, {0, sw / 2, 0}, {0, 0, sh / 2}, s);
  } else if (c == "poster") {
    const double w = p.get("width", 0.42, 0.1, 2.0);
    const double h = p.get("height", 0.594, 0.1, 2.0);
    const int pic = static_cast<int>(p.get("picture", 1, 0, 3));
    const int tex = b.add_texture(picture(pic, o.seed, 256, static_cast<int>(256 * h / w)));
    const uint16_t s = b.add_surface(mat({0.9, 0.9, 0.9}, 0.05), tex);
    b.add_quad({0.0, 0, h / 2}, {0, w / 2, 0}, {0, 0, h / 2}, s);
  } else if (c == "checkerboard") {
    const int cols = static_cast<int>(p.get("cols", 8, 2, 40));
    const int rows = static_cast<int>(p.get("rows", 6, 2, 40));
    const double square = p.get("square", 0.04, 0.005, 0.5);
    const double margin = p.get("margin", 1.0, 0.0, 5.0);
    const bool printed = p.flag("pattern", true);
    // (cols + 1) x (rows + 1) squares inside a white margin; 32 texels per square.
    constexpr int kTexels = 32;
    const int border = static_cast<int>(std::round(margin * kTexels));
    cv::Mat img((rows + 1) * kTexels + 2 * border, (cols + 1) * kTexels + 2 * border, CV_8UC3,
      cv::Scalar(235, 235, 235));
    for (int r = 0; printed && r <= rows; ++r) {
      for (int q = 0; q <= cols; ++q) {
        if ((r + q) % 2 == 0) {
          cv::rectangle(img, cv::Rect(border + q * kTexels, border + r * kTexels, kTexels, kTexels),
            cv::Scalar(20, 20, 20), cv::FILLED);
        }
      }
    }
    // A plain board (pattern 0) may be given its size directly.
    const double w = printed ? (cols + 1 + 2 * margin) * square : p.get("width", (cols + 1 + 2 * margin) * square, 0.01, 4.0);
    const double h = printed ? (rows + 1 + 2 * margin) * square : p.get("height", (rows + 1 + 2 * margin) * square, 0.01, 4.0);
    const int tex = b.add_texture(to_texture(img));
    const uint16_t s = b.add_surface(mat({0.92, 0.92, 0.92}, 0.02), tex);
    b.add_quad({0.0, 0, h / 2}, {0, w / 2, 0}, {0, 0, h / 2}, s);
  } else {
    throw std::invalid_argument("object '" + o.id + "': unknown class '" + c + "'");
  }
}

}  // namespace

uint8_t class_id(const std::string& object_class)
{
  for (const auto& [n, id] : class_table()) {
    if (n == object_class) {
      return id;
    }
  }
  throw std::invalid_argument("unknown object class '" + object_class + "'");
}

std::string class_name(uint8_t id)
{
  for (const auto& [n, cid] : class_table()) {
    if (cid == id) {
      return n;
    }
  }
  switch (id) {
    case kClassNone: return "none";
    case kClassWall: return "wall";
    case kClassFloor: return "floor";
    case kClassCeiling: return "ceiling";
    case kClassDoor: return "door";
    case kClassDoorHandle: return "door_handle";
    case kClassFurniture: return "furniture";
    default: return "unknown";
  }
}

const std::vector<std::string>& object_classes()
{
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& [n, id] : class_table()) {
      v.push_back(n);
    }
    return v;
  }();
  return names;
}

std::pair<Eigen::Vector3f, Eigen::Vector3f> Mesh::bounds() const
{
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (const auto& v : vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return {lo, hi};
}

Eigen::Matrix3d pose_rotation(const Pose3D& p)
{
  return (Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p.pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(p.roll, Eigen::Vector3d::UnitX()))
    .toRotationMatrix();
}

Mesh make_object_mesh(const SceneObject& o)
{
  Mesh m;
  MeshBuilder b(m);
  const std::string& c = o.object_class;
  if (c == "mug") {
    build_mug(o, b);
  } else if (c == "paper_cup") {
    build_paper_cup(o, b);
  } else if (c == "stapler") {
    build_stapler(o, b);
  } else if (c == "can" || c == "glass" || c == "bottle") {
    build_lathe_object(o, b);
  } else {
    build_boxy(o, b);
  }
  return m;
}

std::map<std::string, double> sample_object_params(const std::string& c, uint32_t seed)
{
  std::mt19937 rng(seed * 2654435761u + 12345u);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto uni = [&](double lo, double hi) { return std::round((lo + (hi - lo) * U(rng)) * 1e4) / 1e4; };
  auto pick = [&](int n) { return static_cast<double>(rng() % static_cast<uint32_t>(n)); };
  std::map<std::string, double> p;
  auto color = [&](const std::string& prefix, const std::vector<Eigen::Vector3d>& palette) {
    const Eigen::Vector3d& c0 = palette[rng() % palette.size()];
    p[prefix + "_r"] = std::clamp(std::round((c0.x() + uni(-0.05, 0.05)) * 1e3) / 1e3, 0.0, 1.0);
    p[prefix + "_g"] = std::clamp(std::round((c0.y() + uni(-0.05, 0.05)) * 1e3) / 1e3, 0.0, 1.0);
    p[prefix + "_b"] = std::clamp(std::round((c0.z() + uni(-0.05, 0.05)) * 1e3) / 1e3, 0.0, 1.0);
  };
  const std::vector<Eigen::Vector3d> mug_colors = {{0.92, 0.92, 0.9}, {0.1, 0.1, 0.1},   {0.75, 0.1, 0.1},
                                                   {0.1, 0.25, 0.6},  {0.95, 0.8, 0.2},  {0.2, 0.55, 0.3},
                                                   {0.9, 0.5, 0.6},   {0.55, 0.35, 0.2}, {0.6, 0.6, 0.65}};
  const std::vector<Eigen::Vector3d> vivid = {{0.8, 0.1, 0.1}, {0.1, 0.3, 0.8}, {0.1, 0.6, 0.2},
                                              {0.9, 0.7, 0.1}, {0.5, 0.2, 0.6}, {0.1, 0.1, 0.1}};
  if (c == "mug") {
    p["radius"] = uni(0.035, 0.046);
    p["height"] = uni(0.085, 0.115);
    p["taper"] = U(rng) < 0.6 ? 0.0 : uni(0.08, 0.3);
    p["wall"] = uni(0.004, 0.007);
    p["handle"] = 1;
    p["handle_radius"] = uni(0.022, 0.034);
    p["handle_thickness"] = uni(0.005, 0.009);
    color("color", mug_colors);
    p["band"] = U(rng) < 0.35 ? 1 : 0;
    color("band", vivid);
    p["band_center"] = uni(0.3, 0.8);
    p["band_height"] = uni(0.05, 0.25);
    p["print"] = pick(4);
  } else if (c == "paper_cup") {
    p["radius_bottom"] = uni(0.022, 0.03);
    p["radius_top"] = uni(0.035, 0.045);
    p["height"] = uni(0.08, 0.12);
    p["lid"] = U(rng) < 0.4 ? 1 : 0;
    color("color", {{0.95, 0.95, 0.92}, {0.95, 0.93, 0.85}, {0.85, 0.75, 0.6}});
    p["band"] = U(rng) < 0.7 ? 1 : 0;
    color("band", vivid);
  } else if (c == "stapler") {
    p["length"] = uni(0.12, 0.2);
    p["width"] = uni(0.032, 0.05);
    p["height"] = uni(0.04, 0.065);
    p["open"] = U(rng) < 0.3 ? 1 : 0;
    p["open_angle"] = uni(0.3, 1.2);
    color("color", {{0.1, 0.1, 0.1}, {0.7, 0.1, 0.1}, {0.1, 0.2, 0.6}, {0.6, 0.6, 0.62}});
  } else if (c == "can") {
    p["radius"] = uni(0.031, 0.034);
    p["height"] = uni(0.11, 0.125);
    color("color", vivid);
  } else if (c == "glass") {
    p["radius"] = uni(0.03, 0.04);
    p["height"] = uni(0.08, 0.13);
    p["taper"] = uni(0.0, 0.25);
  } else if (c == "bottle") {
    p["radius"] = uni(0.03, 0.04);
    p["height"] = uni(0.18, 0.26);
    p["neck_radius"] = uni(0.011, 0.016);
    color("color", {{0.2, 0.5, 0.8}, {0.2, 0.6, 0.3}, {0.85, 0.85, 0.85}});
    color("cap", vivid);
  } else if (c == "book") {
    p["size_x"] = uni(0.14, 0.22);
    p["size_y"] = uni(0.2, 0.3);
    p["size_z"] = uni(0.015, 0.05);
    color("color", vivid);
  } else if (c == "box") {
    p["size_x"] = uni(0.08, 0.3);
    p["size_y"] = uni(0.08, 0.25);
    p["size_z"] = uni(0.05, 0.2);
    color("color", {{0.6, 0.45, 0.3}, {0.85, 0.85, 0.8}, {0.3, 0.3, 0.35}});
  } else if (c == "tape_dispenser") {
    p["length"] = uni(0.12, 0.17);
    p["width"] = uni(0.05, 0.07);
    p["height"] = uni(0.06, 0.08);
    color("color", {{0.1, 0.1, 0.1}, {0.2, 0.3, 0.7}, {0.7, 0.2, 0.2}});
  } else if (c == "phone") {
    p["length"] = uni(0.13, 0.16);
    p["width"] = uni(0.065, 0.078);
    p["thickness"] = uni(0.007, 0.01);
    color("color", {{0.1, 0.1, 0.12}, {0.85, 0.85, 0.87}});
  } else if (c == "keyboard") {
    p["length"] = uni(0.36, 0.46);
    p["width"] = uni(0.12, 0.16);
    p["height"] = uni(0.02, 0.03);
    color("color", {{0.1, 0.1, 0.1}, {0.85, 0.85, 0.85}});
  } else if (c == "monitor") {
    p["screen_width"] = uni(0.45, 0.6);
    p["screen_height"] = uni(0.26, 0.34);
    p["stand_height"] = uni(0.07, 0.14);
    p["picture"] = pick(4);
  } else if (c == "poster") {
    p["width"] = uni(0.3, 0.7);
    p["height"] = uni(0.4, 0.9);
    p["picture"] = 1 + pick(3);
  } else if (c == "checkerboard") {
    p["cols"] = 8;
    p["rows"] = 6;
    p["square"] = 0.04;
    p["margin"] = 1;
    p["pattern"] = 1;
  } else {
    throw std::invalid_argument("sample_object_params: unknown object class '" + c + "'");
  }
  return p;
}

}  // namespace mantis_sim
