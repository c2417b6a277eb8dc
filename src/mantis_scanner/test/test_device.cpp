#include <mantis_scanner/device.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <poll.h>
#include <pty.h>
#include <string>
#include <termios.h>
#include <thread>
#include <unistd.h>

using namespace mantis_scanner;
namespace fs = std::filesystem;

namespace
{

fs::path fresh_dir(const std::string & name)
{
  const fs::path d = fs::path(MANTIS_TEST_BINARY_DIR) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write_frame(const fs::path & p, int value)
{
  cv::imwrite(p.string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(value, value, value)));
}

// A fake stage on the master side of a pseudo-terminal, speaking the documented protocol:
// 100 ticks per degree.
class FakeStage
{
public:
  FakeStage()
  {
    char name[256];
    termios tio{};
    cfmakeraw(&tio);
    if (openpty(&master_, &slave_, name, &tio, nullptr) != 0) {
      throw std::runtime_error("openpty failed");
    }
    path_ = name;
    thread_ = std::thread([this] {run();});
  }
  ~FakeStage()
  {
    stop_ = true;
    thread_.join();
    ::close(master_);
    ::close(slave_);
  }
  const std::string & path() const {return path_;}
  bool laser() const {return laser_;}
  std::atomic<bool> silent{false};
  std::atomic<int> commands{0};

private:
  void run()
  {
    std::string buf;
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) {
        continue;
      }
      char c[128];
      const ssize_t n = ::read(master_, c, sizeof(c));
      if (n <= 0) {
        continue;
      }
      buf.append(c, static_cast<size_t>(n));
      size_t nl;
      while ((nl = buf.find('\n')) != std::string::npos) {
        const std::string line = buf.substr(0, nl);
        buf.erase(0, nl + 1);
        ++commands;
        if (silent) {
          continue;
        }
        std::string reply;
        if (line.rfind("MOVE ", 0) == 0) {
          try {
            ticks_ = std::lround(std::stod(line.substr(5)) * 100.0);
            reply = "OK " + std::to_string(ticks_);
          } catch (const std::exception &) {
            reply = "ERR bad angle";
          }
        } else if (line == "POS?") {
          reply = "POS " + std::to_string(ticks_);
        } else if (line == "LASER ON" || line == "LASER OFF") {
          laser_ = line == "LASER ON";
          reply = "OK";
        } else {
          reply = "ERR unknown command";
        }
        reply += "\r\n";
        (void)!::write(master_, reply.data(), reply.size());
      }
    }
  }
  int master_ = -1, slave_ = -1;
  std::string path_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> laser_{false};
  long ticks_ = 0;
};

}  // namespace

TEST(Device, RecordedFramesFollowTheCsvIndex)
{
  const fs::path d = fresh_dir("rec_csv");
  write_frame(d / "a.png", 10);
  write_frame(d / "b.png", 20);
  write_frame(d / "c.png", 30);
  std::ofstream(d / "frames.csv") << "file,angle_deg,ticks\n# comment\nc.png,-1.5,-150\na.png,0.5,50\nb.png,2.5,250\n";
  const CameraInfo cam = CameraInfo::pinhole(64, 48, 50, 50, 32, 24);
  RecordedFramesDevice dev({d.string(), "", 1.0, {}, false}, cam);
  dev.start_sweep();
  std::vector<double> angles;
  std::vector<int> values;
  while (auto f = dev.next_frame()) {
    angles.push_back(f->stage_angle_rad * 180.0 / M_PI);
    values.push_back(f->image.at<cv::Vec3b>(0, 0)[0]);
    EXPECT_EQ(f->index, static_cast<int>(angles.size()) - 1);
  }
  ASSERT_EQ(angles.size(), 3u);
  EXPECT_NEAR(angles[0], -1.5, 1e-12);
  EXPECT_NEAR(angles[2], 2.5, 1e-12);
  EXPECT_EQ(values[0], 30);
  dev.start_sweep();
  EXPECT_EQ(dev.next_frame()->stage_ticks, -150);
  EXPECT_EQ(dev.camera_info().width, 64);
}

TEST(Device, RecordedFramesWithoutIndexUseNameNumbers)
{
  const fs::path d = fresh_dir("rec_numbered");
  write_frame(d / "step_num17.jpg", 10);
  write_frame(d / "step_num9.jpg", 20);
  write_frame(d / "step_num1.jpg", 30);
  write_frame(d / "TableCalib.jpg", 40);
  RecordedFramesDevice::Options o;
  o.folder = d.string();
  o.degrees_per_number = 0.9;
  o.grayscale = true;
  RecordedFramesDevice dev(o, CameraInfo::pinhole(64, 48, 50, 50, 32, 24));
  ASSERT_EQ(dev.entries().size(), 3u);  // TableCalib has no number
  EXPECT_EQ(dev.entries()[0].file, "step_num1.jpg");
  EXPECT_EQ(dev.entries()[1].file, "step_num9.jpg");
  EXPECT_NEAR(dev.entries()[2].angle_deg, 17 * 0.9, 1e-12);
  dev.start_sweep();
  EXPECT_EQ(dev.next_frame()->image.channels(), 1);
}

TEST(Device, RecordedFramesErrorsNameTheInput)
{
  const fs::path d = fresh_dir("rec_bad");
  std::ofstream(d / "frames.csv") << "a.png,notanumber\n";
  try {
    RecordedFramesDevice dev({d.string(), "", 1.0, {}, false}, CameraInfo{});
    FAIL() << "no exception";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find("line 1"), std::string::npos);
  }
  EXPECT_THROW(RecordedFramesDevice({(d / "nope").string(), "", 1.0, {}, false}, CameraInfo{}), std::invalid_argument);
  std::ofstream(d / "frames.csv") << "missing.png,1.0\n";
  RecordedFramesDevice dev({d.string(), "", 1.0, {}, false}, CameraInfo{});
  dev.start_sweep();
  EXPECT_THROW(dev.next_frame(), std::runtime_error);
}

TEST(Device, SerialStageSpeaksTheLineProtocolOverAPty)
{
  FakeStage fake;
  SerialStage::Options o;
  o.port = fake.path();
  o.degrees_per_tick = 0.01;
  o.timeout = std::chrono::milliseconds(1000);
  SerialStage stage(o);
  EXPECT_EQ(stage.move_to(12.345), 1235);
  EXPECT_EQ(stage.position(), 1235);
  EXPECT_EQ(stage.move_to(-3.0), -300);
  stage.set_laser(true);
  EXPECT_TRUE(fake.laser());
  stage.set_laser(false);
  EXPECT_FALSE(fake.laser());
  EXPECT_THROW(stage.transact("JUMP"), std::runtime_error);  // ERR reply
  EXPECT_EQ(fake.commands.load(), 6);
}

TEST(Device, SerialStageTimesOutOnASilentStage)
{
  FakeStage fake;
  fake.silent = true;
  SerialStage::Options o;
  o.port = fake.path();
  o.timeout = std::chrono::milliseconds(150);
  SerialStage stage(o);
  try {
    stage.position();
    FAIL() << "no exception";
  } catch (const std::runtime_error & e) {
    EXPECT_NE(std::string(e.what()).find("no reply"), std::string::npos);
  }
  EXPECT_THROW(SerialStage({"/nonexistent/tty", 115200, std::chrono::milliseconds(10), 0.01}), std::runtime_error);
  EXPECT_THROW(SerialStage({fake.path(), 12345, std::chrono::milliseconds(10), 0.01}), std::invalid_argument);
}
