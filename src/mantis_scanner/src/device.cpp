#include <mantis_scanner/device.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace mantis_scanner
{

namespace fs = std::filesystem;

namespace
{
std::string trim(const std::string & s)
{
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) {
    return "";
  }
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}
}  // namespace

RecordedFramesDevice::RecordedFramesDevice(const Options & options, const CameraInfo & camera)
: options_(options), camera_(camera)
{
  if (!fs::is_directory(options_.folder)) {
    throw std::invalid_argument("recorded frames: folder '" + options_.folder + "' does not exist");
  }
  std::string index = options_.index_file;
  if (index.empty() && fs::exists(fs::path(options_.folder) / "frames.csv")) {
    index = (fs::path(options_.folder) / "frames.csv").string();
  }
  auto excluded = [&](const std::string & name) {
      return std::find(options_.exclude.begin(), options_.exclude.end(), name) != options_.exclude.end();
    };
  if (!index.empty()) {
    std::ifstream is(index);
    if (!is) {
      throw std::invalid_argument("recorded frames: cannot open index '" + index + "'");
    }
    std::string line;
    int lineno = 0;
    while (std::getline(is, line)) {
      ++lineno;
      line = trim(line);
      if (line.empty() || line[0] == '#' || line.rfind("file", 0) == 0) {
        continue;
      }
      std::vector<std::string> f;
      std::stringstream ss(line);
      std::string cell;
      while (std::getline(ss, cell, ',')) {
        f.push_back(trim(cell));
      }
      if (f.size() < 2 || f.size() > 3) {
        throw std::invalid_argument("recorded frames: index '" + index + "' line " + std::to_string(lineno) +
                ": expected file,angle_deg[,ticks]");
      }
      Entry e;
      e.file = f[0];
      try {
        size_t used = 0;
        e.angle_deg = std::stod(f[1], &used);
        if (used != f[1].size()) {throw std::invalid_argument("trailing");}
        if (f.size() == 3) {
          e.ticks = std::stoll(f[2], &used);
          if (used != f[2].size()) {throw std::invalid_argument("trailing");}
        }
      } catch (const std::logic_error &) {
        throw std::invalid_argument("recorded frames: index '" + index + "' line " + std::to_string(lineno) +
                ": angle_deg / ticks are not numbers");
      }
      if (!excluded(e.file)) {
        entries_.push_back(e);
      }
    }
  } else {
    static const std::regex kNumbered(R"(^(.*?)(\d+)\.(png|jpg|jpeg|bmp|PNG|JPG|JPEG|BMP)$)");
    std::vector<std::pair<long, std::string>> found;
    for (const auto & de : fs::directory_iterator(options_.folder)) {
      const std::string name = de.path().filename().string();
      std::smatch m;
      if (de.is_regular_file() && std::regex_match(name, m, kNumbered) && !excluded(name)) {
        found.emplace_back(std::stol(m[2].str()), name);
      }
    }
    std::sort(found.begin(), found.end());
    for (const auto & [num, name] : found) {
      Entry e;
      e.file = name;
      e.angle_deg = static_cast<double>(num) * options_.degrees_per_number;
      e.ticks = num;
      entries_.push_back(e);
    }
  }
  if (entries_.empty()) {
    throw std::invalid_argument("recorded frames: no frames in '" + options_.folder + "'");
  }
}

void RecordedFramesDevice::start_sweep()
{
  next_ = 0;
}

std::optional<DeviceFrame> RecordedFramesDevice::next_frame()
{
  if (next_ >= entries_.size()) {
    return std::nullopt;
  }
  const Entry & e = entries_[next_];
  DeviceFrame f;
  const std::string path = (fs::path(options_.folder) / e.file).string();
  f.image = cv::imread(path, options_.grayscale ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  if (f.image.empty()) {
    throw std::runtime_error("recorded frames: cannot read '" + path + "'");
  }
  if (camera_.width > 0 && (f.image.cols != camera_.width || f.image.rows != camera_.height)) {
    throw std::runtime_error("recorded frames: '" + path + "' is " + std::to_string(f.image.cols) + "x" +
            std::to_string(f.image.rows) + ", the camera is " + std::to_string(camera_.width) + "x" +
            std::to_string(camera_.height));
  }
  f.stage_angle_rad = e.angle_deg * M_PI / 180.0;
  f.stage_ticks = e.ticks;
  f.index = static_cast<int>(next_);
  f.source = path;
  ++next_;
  return f;
}

struct StageCameraDevice::Capture
{
  cv::VideoCapture cap;
};

StageCameraDevice::StageCameraDevice(const Options & options)
: options_(options)
{
  if (options_.frames < 2) {
    throw std::invalid_argument("StageCameraDevice: frames must be >= 2");
  }
  options_.camera.validate();
  stage_ = std::make_unique<SerialStage>(options_.stage);
  capture_ = std::make_unique<Capture>();
  if (!capture_->cap.open(options_.camera_device, cv::CAP_V4L2)) {
    throw std::runtime_error("StageCameraDevice: cannot open V4L2 camera '" + options_.camera_device + "'");
  }
  capture_->cap.set(cv::CAP_PROP_FRAME_WIDTH, options_.camera.width);
  capture_->cap.set(cv::CAP_PROP_FRAME_HEIGHT, options_.camera.height);
}

StageCameraDevice::~StageCameraDevice() = default;

void StageCameraDevice::start_sweep()
{
  stage_->move_to(options_.start_deg);
  stage_->set_laser(true);
  next_ = 0;
}

std::optional<DeviceFrame> StageCameraDevice::next_frame()
{
  if (next_ >= options_.frames) {
    stage_->set_laser(false);
    return std::nullopt;
  }
  const double deg = options_.start_deg +
    (options_.end_deg - options_.start_deg) * next_ / (options_.frames - 1);
  DeviceFrame f;
  f.stage_ticks = stage_->move_to(deg);
  f.stage_angle_rad = static_cast<double>(f.stage_ticks) * stage_->degrees_per_tick() * M_PI / 180.0;
  for (int i = 0; i < options_.discard_frames; ++i) {
    capture_->cap.grab();
  }
  if (!capture_->cap.read(f.image) || f.image.empty()) {
    throw std::runtime_error("StageCameraDevice: no frame from '" + options_.camera_device + "'");
  }
  if (f.image.cols != options_.camera.width || f.image.rows != options_.camera.height) {
    throw std::runtime_error("StageCameraDevice: camera delivers " + std::to_string(f.image.cols) + "x" +
            std::to_string(f.image.rows) + ", calibration is " + std::to_string(options_.camera.width) +
            "x" + std::to_string(options_.camera.height));
  }
  f.index = next_;
  f.source = options_.camera_device;
  ++next_;
  return f;
}

}  // namespace mantis_scanner
