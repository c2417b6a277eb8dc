// mantis-scanner: calibration and offline triangulation verbs of the laser-line scanner.
#include <mantis_scanner/calibration.hpp>
#include <mantis_scanner/camera_model.hpp>
#include <mantis_scanner/device.hpp>
#include <mantis_scanner/ply.hpp>
#include <mantis_scanner/stripe.hpp>
#include <mantis_scanner/triangulation.hpp>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace mantis_scanner;

namespace
{

std::vector<std::string> list_images(const std::string & dir)
{
  if (!fs::is_directory(dir)) {
    throw std::invalid_argument("--images/--frames: '" + dir + "' is not a directory");
  }
  std::vector<std::string> files;
  for (const auto & e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) {return std::tolower(c);});
    if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp")) {
      files.push_back(e.path().string());
    }
  }
  // Natural order: Image9 before Image10.
  auto key = [](const std::string & s) {
      const std::string n = fs::path(s).stem().string();
      size_t i = n.size();
      while (i > 0 && std::isdigit(static_cast<unsigned char>(n[i - 1]))) {--i;}
      const long num = i < n.size() ? std::stol(n.substr(i)) : -1;
      return std::make_pair(n.substr(0, i), num);
    };
  std::sort(files.begin(), files.end(), [&](const std::string & a, const std::string & b) {
      return key(a) < key(b);
    });
  if (files.empty()) {
    throw std::invalid_argument("'" + dir + "' holds no .png/.jpg/.jpeg/.bmp images");
  }
  return files;
}

LaserChannel parse_channel(const std::string & s)
{
  static const std::map<std::string, LaserChannel> m{{"gray", LaserChannel::kGray},
    {"blue", LaserChannel::kBlue}, {"green", LaserChannel::kGreen}, {"red", LaserChannel::kRed},
    {"green-excess", LaserChannel::kGreenExcess}, {"red-excess", LaserChannel::kRedExcess}};
  const auto it = m.find(s);
  if (it == m.end()) {
    throw std::invalid_argument("--channel '" + s + "': expected gray, blue, green, red, green-excess or red-excess");
  }
  return it->second;
}

void progress(size_t i, size_t n, const std::string & file, const std::string & msg)
{
  spdlog::info("[{}/{}] {}: {}", i, n, fs::path(file).filename().string(), msg);
}

std::string json_array(const std::vector<double> & v)
{
  std::ostringstream os;
  os.precision(10);
  os << "[";
  for (size_t i = 0; i < v.size(); ++i) {
    os << (i ? ", " : "") << v[i];
  }
  os << "]";
  return os.str();
}

struct CalibCameraArgs
{
  std::string images, board, out, name = "camera";
  double square = 0.0;
  bool json = false, fix_aspect = false, zero_tangent = false;
  int subpix = 11;
};

int run_calibrate_camera(const CalibCameraArgs & a)
{
  const BoardSpec board = BoardSpec::parse(a.board, a.square);
  CameraCalibrationOptions opt;
  opt.fix_aspect_ratio = a.fix_aspect;
  opt.zero_tangent_dist = a.zero_tangent;
  opt.subpix_window = a.subpix;
  const auto files = list_images(a.images);
  spdlog::info("calibrating from {} images in {}", files.size(), a.images);
  CameraCalibrationResult r = calibrate_camera(files, board, opt, progress);
  r.info.camera_name = a.name;
  save_camera_info(r.info, a.out);
  const auto & ci = r.info;
  if (a.json) {
    std::printf("{\"fx\": %.6f, \"fy\": %.6f, \"cx\": %.6f, \"cy\": %.6f, \"distortion\": %s, "
      "\"rms_px\": %.6f, \"image_count\": %zu, \"rejected_count\": %zu}\n",
      ci.fx(), ci.fy(), ci.cx(), ci.cy(), json_array(ci.distortion).c_str(), r.rms_px,
      r.used_images.size(), r.rejected_images.size());
  } else {
    std::printf("images used   %zu (board not found in %zu)\n", r.used_images.size(), r.rejected_images.size());
    std::printf("fx %.4f  fy %.4f  cx %.4f  cy %.4f\n", ci.fx(), ci.fy(), ci.cx(), ci.cy());
    std::printf("distortion (k1 k2 p1 p2 k3) %s\n", json_array(ci.distortion).c_str());
    std::printf("RMS reprojection error %.4f px\n", r.rms_px);
    std::printf("written %s\n", a.out.c_str());
  }
  return 0;
}

struct CalibLaserArgs
{
  std::string camera, images, board, out, angles, channel = "green";
  double square = 0.0, margin = 2.0, min_contrast = 20.0;
  int tophat = 15;
  bool json = false;
};

// --angles file: CSV lines `file,ticks` (file name relative to --images; '#' comments).
std::map<std::string, double> read_angles(const std::string & path)
{
  std::ifstream is(path);
  if (!is) {
    throw std::invalid_argument("--angles: cannot open '" + path + "'");
  }
  std::map<std::string, double> m;
  std::string line;
  int n = 0;
  while (std::getline(is, line)) {
    ++n;
    if (line.empty() || line[0] == '#' || line.rfind("file", 0) == 0) {
      continue;
    }
    const auto c = line.find(',');
    if (c == std::string::npos) {
      throw std::invalid_argument("--angles '" + path + "' line " + std::to_string(n) + ": expected file,ticks");
    }
    try {
      m[line.substr(0, c)] = std::stod(line.substr(c + 1));
    } catch (const std::logic_error &) {
      throw std::invalid_argument("--angles '" + path + "' line " + std::to_string(n) + ": ticks is not a number");
    }
  }
  return m;
}

int run_calibrate_laser(const CalibLaserArgs & a)
{
  const BoardSpec board = BoardSpec::parse(a.board, a.square);
  const CameraModel camera(load_camera_info(a.camera));
  LaserCalibrationOptions opt;
  opt.stripe.channel = parse_channel(a.channel);
  opt.stripe.min_contrast = a.min_contrast;
  opt.board_margin_squares = a.margin;
  opt.stripe.tophat_width_px = a.tophat;
  const auto files = list_images(a.images);
  StageModel model;
  PlaneFit fit;
  std::string extra;
  if (a.angles.empty()) {
    const LaserCalibrationResult r = calibrate_laser_plane(camera, files, board, opt, progress);
    fit = r.fit;
    model.base_plane = fit.plane;
  } else {
    // Several stage positions: one plane per position, then the rotation axis through them.
    const auto angles = read_angles(a.angles);
    std::map<double, std::vector<std::string>> groups;
    for (const auto & f : files) {
      const auto it = angles.find(fs::path(f).filename().string());
      if (it != angles.end()) {
        groups[it->second].push_back(f);
      }
    }
    if (groups.size() < 2) {
      throw std::invalid_argument("--angles '" + a.angles + "': images at fewer than 2 stage positions");
    }
    std::vector<PlaneAtAngle> planes;
    double ss = 0.0;
    size_t pts = 0;
    for (const auto & [ticks, group] : groups) {
      const LaserCalibrationResult r = calibrate_laser_plane(camera, group, board, opt, progress);
      planes.push_back({r.fit.plane, ticks});
      ss += r.fit.rms_m * r.fit.rms_m * static_cast<double>(r.fit.inliers);
      pts += r.fit.inliers;
      spdlog::info("stage position {}: plane rms {:.3f} mm from {} points", ticks, 1e3 * r.fit.rms_m, r.fit.inliers);
    }
    double axis_rms = 0.0;
    model = fit_stage_model(planes, &axis_rms);
    fit.plane = model.base_plane;
    fit.rms_m = std::sqrt(ss / static_cast<double>(std::max<size_t>(pts, 1)));
    fit.inliers = pts;
    std::ostringstream os;
    os.precision(10);
    os << ", \"stage\": {\"axis_point\": " << json_array({model.axis_point.x(), model.axis_point.y(),
      model.axis_point.z()}) << ", \"axis_direction\": " << json_array({model.axis_direction.x(),
      model.axis_direction.y(), model.axis_direction.z()}) << ", \"angle_offset_rad\": " <<
      model.angle_offset_rad << ", \"encoder_scale_rad_per_tick\": " << model.encoder_scale_rad_per_tick <<
      ", \"axis_rms_mm\": " << 1e3 * axis_rms << ", \"positions\": " << planes.size() << "}";
    extra = os.str();
  }
  save_laser_calibration(model, a.out, 1e3 * fit.rms_m, static_cast<long>(fit.inliers));
  const auto & n = fit.plane.normal;
  if (a.json) {
    std::printf("{\"normal\": [%.9f, %.9f, %.9f], \"d\": %.9f, \"rms_mm\": %.6f, \"points\": %zu%s}\n",
      n.x(), n.y(), n.z(), fit.plane.d, 1e3 * fit.rms_m, fit.inliers, extra.c_str());
  } else {
    std::printf("laser plane n.x + d = 0 (camera optical frame, m)\n");
    std::printf("normal [%.6f, %.6f, %.6f]  d %.6f m\n", n.x(), n.y(), n.z(), fit.plane.d);
    std::printf("RMS residual %.4f mm over %zu inlier points (%zu total)\n", 1e3 * fit.rms_m, fit.inliers, fit.total);
    if (!extra.empty()) {
      std::printf("stage axis through [%.4f %.4f %.4f] direction [%.4f %.4f %.4f], scale %.6g rad/tick\n",
        model.axis_point.x(), model.axis_point.y(), model.axis_point.z(), model.axis_direction.x(),
        model.axis_direction.y(), model.axis_direction.z(), model.encoder_scale_rad_per_tick);
    }
    std::printf("written %s\n", a.out.c_str());
  }
  return 0;
}

struct TriangulateArgs
{
  std::string camera, laser, frames, out, channel = "green", index;
  std::vector<std::string> exclude{"TableCalib.jpg"};
  double min_contrast = 20.0, degrees_per_number = 1.0;
  bool ascii = false, json = false;
};

int run_triangulate(const TriangulateArgs & a)
{
  const CameraInfo info = load_camera_info(a.camera);
  const CameraModel camera(info);
  const StageModel stage = load_laser_calibration(a.laser);
  RecordedFramesDevice::Options dopt;
  dopt.folder = a.frames;
  dopt.index_file = a.index;
  dopt.exclude = a.exclude;
  dopt.degrees_per_number = a.degrees_per_number;
  RecordedFramesDevice dev(dopt, info);
  StripeParams sp;
  sp.channel = parse_channel(a.channel);
  sp.min_contrast = a.min_contrast;
  const StripeExtractor ex(sp);
  TriangulationParams tp;
  tp.min_contrast = a.min_contrast;
  std::vector<ScanPoint> points;
  dev.start_sweep();
  size_t rows_found = 0, rows_total = 0, frames = 0;
  while (auto f = dev.next_frame()) {
    StripeProfile prof;
    ex.extract(f->image, prof);
    // A rotating laser follows the stage angle; a fixed laser (turntable scanner) keeps its plane.
    const Plane plane = stage.rotating ? stage.plane_at_angle(f->stage_angle_rad) : stage.base_plane;
    const size_t n = triangulate_profile(camera, plane, prof, tp, f->index, points);
    rows_found += static_cast<size_t>(prof.found_count());
    rows_total += static_cast<size_t>(prof.rows());
    ++frames;
    spdlog::info("[{}/{}] {}: stripe on {} rows, {} points", frames, dev.entries().size(),
      fs::path(f->source).filename().string(), prof.found_count(), n);
  }
  write_ply(a.out, points, a.ascii ? PlyFormat::kAscii : PlyFormat::kBinaryLittleEndian);
  if (a.json) {
    std::printf("{\"frames\": %zu, \"points\": %zu, \"rows_with_stripe\": %zu, \"rows\": %zu, \"out\": \"%s\"}\n",
      frames, points.size(), rows_found, rows_total, a.out.c_str());
  } else {
    std::printf("%zu frames, stripe on %zu of %zu rows, %zu points written to %s\n", frames, rows_found,
      rows_total, points.size(), a.out.c_str());
  }
  return 0;
}

struct HandEyeArgs
{
  std::string pairs, out;
  double huber = 0.0;
  bool json = false;
};

// CSV lines: cam_x,cam_y,cam_z,arm_x,arm_y,arm_z (metres); '#' comments and a header are skipped.
int run_hand_eye(const HandEyeArgs & a)
{
  std::ifstream is(a.pairs);
  if (!is) {
    throw std::invalid_argument("--pairs: cannot open '" + a.pairs + "'");
  }
  std::vector<Eigen::Vector3d> cam, arm;
  std::string line;
  int n = 0;
  while (std::getline(is, line)) {
    ++n;
    if (line.empty() || line[0] == '#' || std::isalpha(static_cast<unsigned char>(line[0]))) {
      continue;
    }
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ls(line);
    double v[6];
    for (double & x : v) {
      if (!(ls >> x)) {
        throw std::invalid_argument("--pairs '" + a.pairs + "' line " + std::to_string(n) +
                ": expected 6 numbers cam_x,cam_y,cam_z,arm_x,arm_y,arm_z");
      }
    }
    cam.emplace_back(v[0], v[1], v[2]);
    arm.emplace_back(v[3], v[4], v[5]);
  }
  RigidFitOptions opt;
  opt.huber_loss_m = a.huber;
  const RigidFit fit = fit_rigid_transform(cam, arm, opt);
  const Eigen::Quaterniond q(fit.T_target_source.linear());
  const Eigen::Vector3d t = fit.T_target_source.translation();
  if (!a.out.empty()) {
    std::ofstream os(a.out);
    os.precision(12);
    os << "# T_arm_base_camera_optical_frame: p_arm = R p_camera + t\nparent_frame: arm_base\n"
      "child_frame: camera_optical_frame\ntranslation: [" << t.x() << ", " << t.y() << ", " << t.z() <<
      "]\nrotation_xyzw: [" << q.x() << ", " << q.y() << ", " << q.z() << ", " << q.w() << "]\nrms_m: " <<
      fit.rms_m << "\npairs: " << cam.size() << "\n";
    if (!os) {
      throw std::runtime_error("cannot write '" + a.out + "'");
    }
  }
  std::printf(a.json ?
    "{\"translation\": [%.9f, %.9f, %.9f], \"rotation_xyzw\": [%.9f, %.9f, %.9f, %.9f], \"rms_mm\": %.6f, "
    "\"closed_form_rms_mm\": %.6f, \"pairs\": %zu}\n" :
    "translation [%.6f %.6f %.6f] m\nrotation xyzw [%.6f %.6f %.6f %.6f]\nresidual RMS %.4f mm "
    "(closed form %.4f mm) over %zu pairs\n",
    t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w(), 1e3 * fit.rms_m, 1e3 * fit.closed_form_rms_m, cam.size());
  return 0;
}

}  // namespace

int main(int argc, char ** argv)
{
  spdlog::set_default_logger(spdlog::stderr_color_mt("mantis-scanner"));
  CLI::App app{"mantis-scanner: laser-line scanner calibration and offline triangulation.\n"
    "Frames: camera optical frame (x right, y down, z forward), metres."};
  app.require_subcommand(1);

  CalibCameraArgs cc;
  auto * c1 = app.add_subcommand("calibrate-camera",
      "Intrinsics (plumb_bob) from checkerboard images; writes ROS camera_info YAML.");
  c1->add_option("--images", cc.images, "folder of checkerboard images")->required();
  c1->add_option("--board", cc.board, "inner corners COLSxROWS, e.g. 8x6")->required();
  c1->add_option("--square", cc.square, "square size, metres")->required();
  c1->add_option("--out", cc.out, "camera_info YAML to write")->required();
  c1->add_option("--name", cc.name, "camera_name in the file");
  c1->add_option("--subpix-window", cc.subpix, "cornerSubPix half window, px");
  c1->add_flag("--fix-aspect-ratio", cc.fix_aspect, "keep fx/fy = 1 (CALIB_FIX_ASPECT_RATIO)");
  c1->add_flag("--zero-tangent", cc.zero_tangent, "p1 = p2 = 0 (CALIB_ZERO_TANGENT_DIST)");
  c1->add_flag("--json", cc.json, "print one JSON object {fx, fy, cx, cy, distortion, rms_px, image_count}");

  CalibLaserArgs cl;
  auto * c2 = app.add_subcommand("calibrate-laser",
      "Laser plane from checkerboard images with the laser line on the board; writes laser.yaml.\n"
      "With --angles (CSV `file,ticks` per image) one plane is fitted per stage position and the\n"
      "rotation axis, angle offset and encoder scale are fitted through them.");
  c2->add_option("--camera", cl.camera, "camera_info YAML")->required();
  c2->add_option("--images", cl.images, "folder of board images with the laser line")->required();
  c2->add_option("--board", cl.board, "inner corners COLSxROWS, e.g. 8x6")->required();
  c2->add_option("--square", cl.square, "square size, metres")->required();
  c2->add_option("--out", cl.out, "laser YAML to write")->required();
  c2->add_option("--angles", cl.angles, "CSV file,ticks: stage position of each image");
  c2->add_option("--margin", cl.margin, "board polygon margin beyond the inner corners, squares");
  c2->add_option("--channel", cl.channel, "laser channel: gray|blue|green|red|green-excess|red-excess");
  c2->add_option("--min-contrast", cl.min_contrast, "stripe peak contrast threshold, grey levels");
  c2->add_option("--tophat", cl.tophat, "row top-hat width removing the board squares, px (odd; 0 = off)");
  c2->add_flag("--json", cl.json, "print one JSON object {normal, d, rms_mm, points}");

  TriangulateArgs tr;
  auto * c3 = app.add_subcommand("triangulate",
      "Triangulates the stripe of every recorded frame with the laser calibration; writes PLY.\n"
      "Frames: folder/frames.csv (file,angle_deg[,ticks]) or name-numbered images.");
  c3->add_option("--camera", tr.camera, "camera_info YAML")->required();
  c3->add_option("--laser", tr.laser, "laser YAML (plane, optional stage)")->required();
  c3->add_option("--frames", tr.frames, "folder of frames")->required();
  c3->add_option("--out", tr.out, "PLY file to write (x y z intensity)")->required();
  c3->add_option("--index", tr.index, "frame index CSV (default: FRAMES/frames.csv if present)");
  c3->add_option("--exclude", tr.exclude, "file names that are not frames")->capture_default_str();
  c3->add_option("--degrees-per-number", tr.degrees_per_number, "stage angle per name number (no index)");
  c3->add_option("--channel", tr.channel, "laser channel: gray|blue|green|red|green-excess|red-excess");
  c3->add_option("--min-contrast", tr.min_contrast, "stripe peak contrast threshold, grey levels");
  c3->add_flag("--ascii", tr.ascii, "ASCII PLY (default binary little endian)");
  c3->add_flag("--json", tr.json, "print one JSON object {frames, points, rows_with_stripe, rows}");

  HandEyeArgs he;
  auto * c4 = app.add_subcommand("calibrate-hand-eye",
      "Scanner-to-manipulator transform from point pairs (Umeyama + Ceres refinement).");
  c4->add_option("--pairs", he.pairs, "CSV cam_x,cam_y,cam_z,arm_x,arm_y,arm_z per line, metres")->required();
  c4->add_option("--out", he.out, "YAML file for T_arm_base_camera");
  c4->add_option("--huber", he.huber, "Huber loss scale in metres (0 = plain least squares)");
  c4->add_flag("--json", he.json, "print one JSON object");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*c1) {return run_calibrate_camera(cc);}
    if (*c2) {return run_calibrate_laser(cl);}
    if (*c3) {return run_triangulate(tr);}
    if (*c4) {return run_hand_eye(he);}
  } catch (const std::exception & e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
