// Scanner hardware abstraction: a sweep is a sequence of camera frames, each with the stage
// angle it was taken at. Back-ends: recorded frames from a folder, and a serial stage with a
// V4L2 camera. (A simulator back-end lives in the simulator package.)
#pragma once

#include <mantis_scanner/camera_model.hpp>

#include <opencv2/core.hpp>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace mantis_scanner
{

struct DeviceFrame
{
  cv::Mat image;               ///< CV_8UC3 BGR or CV_8UC1
  double stage_angle_rad = 0;  ///< stage angle at exposure
  std::int64_t stage_ticks = 0;
  int index = 0;               ///< position in the sweep
  std::string source;          ///< file name or device description
};

class ScannerDevice
{
public:
  virtual ~ScannerDevice() = default;
  /// Prepares a sweep (moves the stage to its start, switches the laser on).
  virtual void start_sweep() = 0;
  /// The next frame of the sweep, or nullopt at its end.
  virtual std::optional<DeviceFrame> next_frame() = 0;
  virtual CameraInfo camera_info() const = 0;
};

/// Frames recorded in a folder.
///
/// Index: `frames.csv` in the folder (or the file given), one line per frame
/// `file,angle_deg[,ticks]`; lines starting with '#' and a header line starting with `file`
/// are skipped; frames are played in file order. Without an index, every .png/.jpg/.jpeg/.bmp
/// whose name ends in a number (e.g. step_num17.jpg) is played in numeric order, with
/// angle = number * degrees_per_number (the folder name pattern of turntable recordings).
/// Files named in `exclude` (an ambient or empty-table frame, say) are skipped either way.
class RecordedFramesDevice : public ScannerDevice
{
public:
  struct Options
  {
    std::string folder;
    std::string index_file;           ///< empty: folder/frames.csv if present
    double degrees_per_number = 1.0;  ///< for name-numbered frames without index
    std::vector<std::string> exclude; ///< file names to skip (e.g. TableCalib.jpg)
    bool grayscale = false;           ///< load as CV_8UC1
  };
  RecordedFramesDevice(const Options & options, const CameraInfo & camera);

  void start_sweep() override;
  std::optional<DeviceFrame> next_frame() override;
  CameraInfo camera_info() const override {return camera_;}

  struct Entry
  {
    std::string file;
    double angle_deg = 0;
    std::int64_t ticks = 0;
  };
  const std::vector<Entry> & entries() const {return entries_;}

private:
  Options options_;
  CameraInfo camera_;
  std::vector<Entry> entries_;
  size_t next_ = 0;
};

/// Client of the stage's line protocol over a serial port (termios, 8N1, raw).
///
/// Protocol (ASCII, one command per line, '\n' terminated; the stage answers one line):
///   `MOVE <deg>`       -> `OK <ticks>`   move to the absolute angle (degrees), answer when there
///   `POS?`             -> `POS <ticks>`  current encoder position
///   `LASER ON|OFF`     -> `OK`
///   anything malformed -> `ERR <text>`
/// ticks are signed integers; angle = ticks * degrees_per_tick (a calibration value).
class SerialStage
{
public:
  struct Options
  {
    std::string port;                    ///< e.g. /dev/ttyUSB0 or a pty
    int baud = 115200;
    std::chrono::milliseconds timeout{2000};
    double degrees_per_tick = 0.01;
  };
  explicit SerialStage(const Options & options);
  ~SerialStage();
  SerialStage(const SerialStage &) = delete;
  SerialStage & operator=(const SerialStage &) = delete;

  /// Moves to the absolute angle; returns the encoder ticks reported.
  std::int64_t move_to(double degrees);
  std::int64_t position();
  void set_laser(bool on);
  double degrees_per_tick() const {return options_.degrees_per_tick;}

  /// Sends one line and returns the reply line (without '\n'); throws std::runtime_error on
  /// timeout, I/O error or an `ERR` reply.
  std::string transact(const std::string & line);

private:
  Options options_;
  int fd_ = -1;
  std::string pending_;
};

/// Serial stage + V4L2 camera (OpenCV's V4L2 capture): a sweep moves the stage from start to
/// end in equal steps, grabbing one frame per step after the stage reports its position.
class StageCameraDevice : public ScannerDevice
{
public:
  struct Options
  {
    SerialStage::Options stage;
    std::string camera_device = "/dev/video0";
    CameraInfo camera;
    double start_deg = -30.0;
    double end_deg = 30.0;
    int frames = 600;
    int discard_frames = 1;  ///< frames dropped after each move (exposure in flight)
  };
  explicit StageCameraDevice(const Options & options);
  ~StageCameraDevice() override;

  void start_sweep() override;
  std::optional<DeviceFrame> next_frame() override;
  CameraInfo camera_info() const override {return options_.camera;}

private:
  struct Capture;
  Options options_;
  std::unique_ptr<SerialStage> stage_;
  std::unique_ptr<Capture> capture_;
  int next_ = 0;
};

}  // namespace mantis_scanner
