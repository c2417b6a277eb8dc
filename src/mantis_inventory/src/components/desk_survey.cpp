// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_inventory/components/desk_survey.hpp"

#include <sys/resource.h>

#include <opencv2/core.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "mantis_container/component.hpp"
#include "mantis_inventory/figures.hpp"
#include "mantis_msgs/msg/object_record.hpp"
#include "mantis_msgs/msg/plane_array.hpp"
#include "mantis_msgs/msg/sweep_info.hpp"
#include "mantis_msgs/srv/scan.hpp"
#include "mantis_runtime/logging.hpp"
#include "mantis_runtime/tf.hpp"
#include "mantis_sim/world_yaml.hpp"
#include "rcl_interfaces/msg/parameter_type.hpp"
#include "rcl_interfaces/srv/set_parameters.hpp"
#include "sensor_msgs/msg/camera_info.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "std_msgs/msg/string.hpp"
#include "std_srvs/srv/trigger.hpp"
#include "vision_msgs/msg/detection2_d_array.hpp"
#include "vision_msgs/msg/detection3_d_array.hpp"

namespace mantis_inventory
{
namespace
{
using Clock = std::chrono::steady_clock;
using Image = sensor_msgs::msg::Image;
using Det2 = vision_msgs::msg::Detection2DArray;
using Det3 = vision_msgs::msg::Detection3DArray;

int64_t stamp_ns(const builtin_interfaces::msg::Time & t)
{
  return static_cast<int64_t>(t.sec) * 1000000000LL + static_cast<int64_t>(t.nanosec);
}

/// Nanoseconds of the system clock, the clock of MessageInfo::source_timestamp_ns.
int64_t system_ns()
{
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
    std::chrono::system_clock::now().time_since_epoch()).count();
}

/// b - a in seconds; NaN when either is unknown (0).
double seconds(int64_t a_ns, int64_t b_ns)
{
  if (a_ns == 0 || b_ns == 0) {return std::numeric_limits<double>::quiet_NaN();}
  return 1e-9 * static_cast<double>(b_ns - a_ns);
}

Box to_box(const vision_msgs::msg::BoundingBox2D & b)
{
  return Box{b.center.position.x - 0.5 * b.size_x, b.center.position.y - 0.5 * b.size_y, b.size_x, b.size_y};
}

double peak_rss_mb()
{
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // kilobytes on Linux
}

struct Job
{
  std::string desk;
  int desk_index = 0;
  int pose = 0;
};

enum class Phase {kStarting, kSetParams, kTeleport, kSettle, kScan, kCollect, kDone};

struct Collected
{
  int64_t stamp = -1;
  std::shared_ptr<const Det2> truth, detections, baseline;
  std::shared_ptr<const Det3> detections_3d;
  std::shared_ptr<const Image> image;
  // Publication times (system clock, MessageInfo::source_timestamp_ns) of each stage's output,
  // so the breakdown does not depend on when this node's callbacks get to run.
  int64_t t_teleport = 0, t_scan = 0, t_sweep_end = 0, t_depth = 0, t_planes = 0, t_detections = 0,
    t_all = 0;
};

}  // namespace

struct DeskSurvey::State
{
  mantis_sim::World world;
  std::vector<Job> jobs;
  size_t job = 0;
  int attempt = 0;
  Phase phase = Phase::kStarting;
  Clock::time_point phase_since = Clock::now();
  Clock::time_point started = Clock::now();
  Clock::time_point survey_started;
  Clock::time_point last_wait_log = Clock::now();
  bool request_sent = false;
  uint64_t request_id = 0;     ///< replies to earlier requests (abandoned attempts) are ignored
  bool detector_lost = false;  ///< no /detections publisher seen while collecting
  bool reply_ready = false;
  bool reply_ok = false;
  std::string reply_message;
  Collected c;
  std::map<std::string, std::string> aliases;
  SurveyReport report;
  std::shared_ptr<const sensor_msgs::msg::CameraInfo> info;

  mantis::TfBuffer tf{std::chrono::seconds(120)};
  std::unique_ptr<mantis::TransformListener> tf_listener;
  std::shared_ptr<mantis::Client<rcl_interfaces::srv::SetParameters>> set_params;
  std::shared_ptr<mantis::Client<std_srvs::srv::Trigger>> teleport;
  std::shared_ptr<mantis::Client<mantis_msgs::srv::Scan>> scan;
  std::vector<std::shared_ptr<mantis::SubscriptionBase>> subs;
  std::shared_ptr<mantis::Publisher<std_msgs::msg::String>> done_pub;
  std::shared_ptr<mantis::Publisher<mantis_msgs::msg::ObjectRecord>> record_pub;
  std::shared_ptr<mantis::TimerBase> timer;

  /// Sends a request whose reply has `success` and `message`; the reply is kept for the
  /// state machine unless a newer request superseded it.
  template<class Client, class Request>
  void send_request(Client & client, const Request & request)
  {
    client.async_send_request(request, [this, id = ++request_id](auto future) {
        const auto res = future.get();
        if (id != request_id) {return;}
        reply_ok = res->success;
        reply_message = res->message;
        reply_ready = true;
      });
  }

  void enter(Phase p)
  {
    phase = p;
    phase_since = Clock::now();
    reply_ready = false;
    request_sent = false;
  }
  double in_phase_s() const {return std::chrono::duration<double>(Clock::now() - phase_since).count();}
};

DeskSurvey::Params DeskSurvey::declare_params()
{
  Params p;
  p.world = declare_parameter<std::string>("world", "");
  p.office = declare_parameter<std::string>("office", "");
  p.poses_per_desk = declare_parameter<int64_t>("poses_per_desk", p.poses_per_desk);
  p.output_dir = declare_parameter<std::string>("output_dir", p.output_dir);
  p.shutdown_when_done = declare_parameter<bool>("shutdown_when_done", p.shutdown_when_done);
  p.sim_node = declare_parameter<std::string>("sim_node", p.sim_node);
  p.scan_service = declare_parameter<std::string>("scan_service", p.scan_service);
  p.detector_label = declare_parameter<std::string>("detector_label", p.detector_label);
  p.baseline_label = declare_parameter<std::string>("baseline_label", p.baseline_label);
  p.classes = declare_parameter<std::vector<std::string>>("classes", p.classes);
  p.class_aliases = declare_parameter<std::vector<std::string>>("class_aliases", p.class_aliases);
  p.min_box_side = declare_parameter<int64_t>("min_box_side", p.min_box_side);
  p.max_occlusion = declare_parameter<double>("max_occlusion", p.max_occlusion);
  p.iou_threshold = declare_parameter<double>("iou_threshold", p.iou_threshold);
  p.settle_s = declare_parameter<double>("settle_s", p.settle_s);
  p.scan_timeout_s = declare_parameter<double>("scan_timeout_s", p.scan_timeout_s);
  p.scan_retries = declare_parameter<int64_t>("scan_retries", p.scan_retries);
  p.start_delay_s = declare_parameter<double>("start_delay_s", p.start_delay_s);
  p.start_timeout_s = declare_parameter<double>("start_timeout_s", p.start_timeout_s);
  p.map_pixels_per_metre = declare_parameter<double>("map_pixels_per_metre", p.map_pixels_per_metre);
  const std::string who = get_fully_qualified_name() + ": parameter ";
  if (p.world.empty()) {
    p.world = std::filesystem::exists(MANTIS_INVENTORY_INSTALLED_WORLD) ? MANTIS_INVENTORY_INSTALLED_WORLD :
      MANTIS_INVENTORY_SOURCE_WORLD;
  }
  if (!std::filesystem::exists(p.world)) {
    throw std::invalid_argument(who + "'world': file '" + p.world + "' does not exist");
  }
  if (p.poses_per_desk < 0) {throw std::invalid_argument(who + "'poses_per_desk' must be >= 0");}
  if (p.output_dir.empty()) {throw std::invalid_argument(who + "'output_dir' must not be empty");}
  if (p.classes.empty()) {throw std::invalid_argument(who + "'classes' must name at least one class");}
  for (const std::string & a : p.class_aliases) {
    const auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == a.size()) {
      throw std::invalid_argument(who + "'class_aliases': entry '" + a + "' is not SIM_CLASS=CLASS");
    }
  }
  if (p.min_box_side < 0) {throw std::invalid_argument(who + "'min_box_side' must be >= 0");}
  if (!(p.max_occlusion >= 0.0 && p.max_occlusion <= 1.0)) {
    throw std::invalid_argument(who + "'max_occlusion' must be in [0, 1]");
  }
  MatchParams{p.iou_threshold}.validate();
  if (!(p.settle_s >= 0.0) || !(p.scan_timeout_s > 0.0) || !(p.start_delay_s >= 0.0) ||
    !(p.start_timeout_s > 0.0))
  {
    throw std::invalid_argument(who + "'settle_s' and 'start_delay_s' must be >= 0, 'scan_timeout_s' and "
            "'start_timeout_s' > 0");
  }
  if (p.scan_retries < 0) {throw std::invalid_argument(who + "'scan_retries' must be >= 0");}
  MapFigureParams{p.map_pixels_per_metre, 0.4}.validate();
  return p;
}

DeskSurvey::DeskSurvey(const mantis::NodeOptions & options)
: Node("desk_survey", options), params_(declare_params()), state_(std::make_unique<State>())
{
  State & s = *state_;
  s.world = mantis_sim::load_world(params_.world);
  const std::string who = get_fully_qualified_name() + ": ";
  // Desks of the office, in annotation order.
  std::string office = params_.office;
  const auto room_of = [&](const std::string & desk) {
      const mantis_sim::Furniture * f = s.world.find_furniture(desk);
      return f ? f->room : std::string();
    };
  if (office.empty()) {
    for (const auto & d : s.world.annotations.desks) {
      const std::string r = room_of(d.desk);
      const auto it = std::find_if(s.world.rooms.begin(), s.world.rooms.end(),
          [&](const mantis_sim::Room & room) {return room.id == r;});
      if (it != s.world.rooms.end() && it->kind == "office") {
        office = r;
        break;
      }
    }
  }
  for (size_t i = 0; i < s.world.annotations.desks.size(); ++i) {
    const auto & d = s.world.annotations.desks[i];
    if (office != "all" && room_of(d.desk) != office) {continue;}
    const size_t n = params_.poses_per_desk == 0 ? d.scan_poses.size() :
      std::min(d.scan_poses.size(), static_cast<size_t>(params_.poses_per_desk));
    for (size_t k = 0; k < n; ++k) {s.jobs.push_back(Job{d.desk, static_cast<int>(i), static_cast<int>(k)});}
  }
  if (s.jobs.empty()) {
    throw std::invalid_argument(who + "parameter 'office': no annotated desk scan pose in room '" + office +
            "' of world '" + params_.world + "'");
  }
  for (const std::string & a : params_.class_aliases) {
    s.aliases[a.substr(0, a.find('='))] = a.substr(a.find('=') + 1);
  }
  s.report.world = params_.world;
  s.report.office = office;
  s.report.detector = params_.detector_label;
  s.report.baseline_detector = params_.baseline_label;
  s.report.classes = params_.classes;

  std::filesystem::create_directories(std::filesystem::path(params_.output_dir) / "scans");

  s.tf_listener = std::make_unique<mantis::TransformListener>(s.tf, *this);
  s.set_params = create_client<rcl_interfaces::srv::SetParameters>(params_.sim_node + "/set_parameters");
  s.teleport = create_client<std_srvs::srv::Trigger>(params_.sim_node + "/teleport");
  s.scan = create_client<mantis_msgs::srv::Scan>(params_.scan_service);
  s.done_pub = create_publisher<std_msgs::msg::String>("/desk_survey/done",
      mantis::QoS(1).reliable().transient_local());
  s.record_pub = create_publisher<mantis_msgs::msg::ObjectRecord>("/inventory/objects",
      mantis::QoS(100).reliable());

  const mantis::QoS qos = mantis::QoS(10).reliable();
  // Only the ground truth and the end of the sweep name the scan's stamp; every other message
  // counts only with that stamp (late results of an abandoned attempt are dropped).
  const auto collecting = [this] {
      return state_->phase == Phase::kScan || state_->phase == Phase::kCollect;
    };
  const auto ours = [this, collecting](const builtin_interfaces::msg::Time & t) {
      return collecting() && state_->c.stamp >= 0 && stamp_ns(t) == state_->c.stamp;
    };
  s.subs.push_back(create_subscription<Det2>("/sim/ground_truth", qos,
      [this, collecting](std::shared_ptr<const Det2> m) {
        if (!collecting() || state_->c.truth) {return;}
        if (state_->c.stamp < 0) {state_->c.stamp = stamp_ns(m->header.stamp);}
        if (stamp_ns(m->header.stamp) == state_->c.stamp) {state_->c.truth = std::move(m);}
      }));
  s.subs.push_back(create_subscription<mantis_msgs::msg::SweepInfo>("/scanner/sweep_info", qos,
      [this, collecting](std::shared_ptr<const mantis_msgs::msg::SweepInfo> m, const mantis::MessageInfo & i) {
        if (!collecting()) {return;}
        if (state_->c.stamp < 0) {state_->c.stamp = stamp_ns(m->header.stamp);}
        if (stamp_ns(m->header.stamp) == state_->c.stamp && !state_->c.t_sweep_end) {
          state_->c.t_sweep_end = i.source_timestamp_ns;
        }
      }));
  s.subs.push_back(create_subscription<Image>("/scanner/depth", mantis::QoS(2).reliable(),
      [this, ours](std::shared_ptr<const Image> m, const mantis::MessageInfo & i) {
        if (ours(m->header.stamp) && !state_->c.t_depth) {state_->c.t_depth = i.source_timestamp_ns;}
      }));
  s.subs.push_back(create_subscription<mantis_msgs::msg::PlaneArray>("/fusion/planes", mantis::QoS(2).reliable(),
      [this, ours](std::shared_ptr<const mantis_msgs::msg::PlaneArray> m, const mantis::MessageInfo & i) {
        if (ours(m->header.stamp) && !state_->c.t_planes) {state_->c.t_planes = i.source_timestamp_ns;}
      }));
  s.subs.push_back(create_subscription<Image>("/camera/image_raw", mantis::QoS(2).reliable(),
      [this, ours](std::shared_ptr<const Image> m) {
        if (ours(m->header.stamp)) {state_->c.image = std::move(m);}
      }));
  s.subs.push_back(create_subscription<sensor_msgs::msg::CameraInfo>("/camera/camera_info",
      mantis::QoS(2).reliable(),
      [this](std::shared_ptr<const sensor_msgs::msg::CameraInfo> m) {state_->info = std::move(m);}));
  s.subs.push_back(create_subscription<Det2>("/detections", qos,
      [this, ours](std::shared_ptr<const Det2> m, const mantis::MessageInfo & i) {
        if (!ours(m->header.stamp)) {return;}
        state_->c.detections = std::move(m);
        state_->c.t_detections = i.source_timestamp_ns;
      }));
  s.subs.push_back(create_subscription<Det3>("/detections_3d", qos,
      [this, ours](std::shared_ptr<const Det3> m) {
        if (ours(m->header.stamp)) {state_->c.detections_3d = std::move(m);}
      }));
  s.subs.push_back(create_subscription<Det2>("/detections_baseline", qos,
      [this, ours](std::shared_ptr<const Det2> m) {
        if (ours(m->header.stamp)) {state_->c.baseline = std::move(m);}
      }));
  s.timer = create_wall_timer(std::chrono::milliseconds(20), [this] {tick();});
  MANTIS_INFO(get_logger(), "survey of {}: {} scan(s) of world {}; outputs in {}", office, s.jobs.size(),
    params_.world, params_.output_dir);
}

DeskSurvey::~DeskSurvey()
{
  state_->timer->cancel();
}

bool DeskSurvey::done() const {return state_->phase == Phase::kDone;}
const SurveyReport & DeskSurvey::report() const {return state_->report;}

namespace
{

/// Ground truth of a scan as scored objects (aliases applied, other classes dropped).
std::vector<TruthObject> to_truth(const Det2 & msg, const std::map<std::string, std::string> & aliases,
  const std::vector<std::string> & classes, const DeskSurvey::Params & p)
{
  std::vector<TruthObject> out;
  for (const auto & d : msg.detections) {
    if (d.results.empty()) {continue;}
    std::string c = d.results[0].hypothesis.class_id;
    if (const auto it = aliases.find(c); it != aliases.end()) {c = it->second;}
    if (std::find(classes.begin(), classes.end(), c) == classes.end()) {continue;}
    TruthObject t;
    t.object_id = d.id;
    t.class_name = c;
    t.box = to_box(d.bbox);
    t.visible_fraction = d.results[0].hypothesis.score;
    t.counted = t.visible_fraction >= 1.0 - p.max_occlusion - 1e-9 &&
      std::min(t.box.w, t.box.h) >= static_cast<double>(p.min_box_side);
    const auto & q = d.results[0].pose.pose.position;
    t.p_map = Eigen::Vector3d(q.x, q.y, q.z);
    out.push_back(t);
  }
  return out;
}

std::vector<DetectedObject> to_detections(const Det2 & msg, const std::vector<std::string> & classes)
{
  std::vector<DetectedObject> out;
  for (const auto & d : msg.detections) {
    if (d.results.empty()) {continue;}
    DetectedObject o;
    o.class_name = d.results[0].hypothesis.class_id;
    if (std::find(classes.begin(), classes.end(), o.class_name) == classes.end()) {continue;}
    o.box = to_box(d.bbox);
    o.probability = d.results[0].hypothesis.score;
    out.push_back(o);
  }
  return out;
}

cv::Mat image_of(const Image & img)
{
  if (img.encoding == "rgb8") {
    return cv::Mat(static_cast<int>(img.height), static_cast<int>(img.width), CV_8UC3,
             const_cast<uint8_t *>(img.data.data()), img.step).clone();
  }
  if (img.encoding == "bgr8") {
    cv::Mat bgr(static_cast<int>(img.height), static_cast<int>(img.width), CV_8UC3,
      const_cast<uint8_t *>(img.data.data()), img.step);
    cv::Mat rgb(bgr.size(), CV_8UC3);
    const int from_to[] = {0, 2, 1, 1, 2, 0};
    cv::mixChannels(&bgr, 1, &rgb, 1, from_to, 3);
    return rgb;
  }
  if (img.encoding == "mono8") {
    return cv::Mat(static_cast<int>(img.height), static_cast<int>(img.width), CV_8UC1,
             const_cast<uint8_t *>(img.data.data()), img.step).clone();
  }
  throw std::invalid_argument("unsupported image encoding '" + img.encoding + "'");
}

}  // namespace

void DeskSurvey::fail_attempt(const std::string & why)
{
  State & s = *state_;
  const Job & job = s.jobs[s.job];
  if (s.attempt < params_.scan_retries) {
    ++s.attempt;
    MANTIS_WARN(get_logger(), "scan {} ({} pose {}): {}; retrying ({}/{})", s.job + 1, job.desk, job.pose,
      why, s.attempt, params_.scan_retries);
    s.enter(Phase::kSetParams);
    return;
  }
  MANTIS_ERROR(get_logger(), "scan {} ({} pose {}) failed: {}", s.job + 1, job.desk, job.pose, why);
  ScanRecord r;
  r.index = static_cast<int>(s.job);
  r.desk = job.desk;
  r.pose = job.pose;
  r.stamp_ns = s.c.stamp;
  r.ok = false;
  r.error = why;
  s.report.scans.push_back(std::move(r));
  next_scan();
}

void DeskSurvey::next_scan()
{
  State & s = *state_;
  s.attempt = 0;
  ++s.job;
  if (s.job < s.jobs.size()) {
    s.enter(Phase::kSetParams);
  } else {
    s.enter(Phase::kDone);
    finish();
  }
}

void DeskSurvey::tick()
{
  State & s = *state_;
  if (s.phase == Phase::kDone) {return;}
  if (s.phase == Phase::kStarting) {
    const auto now = Clock::now();
    const bool ready = s.set_params->service_is_ready() && s.teleport->service_is_ready() &&
      s.scan->service_is_ready() && count_publishers("/detections") > 0 &&
      count_publishers("/fusion/planes") > 0;
    if (!ready) {
      if (std::chrono::duration<double>(now - s.started).count() > params_.start_timeout_s) {
        MANTIS_ERROR(get_logger(), "the pipeline did not come up within start_timeout_s = {} s (a "
          "component failed to load?); giving up", params_.start_timeout_s);
        s.survey_started = now;
        s.enter(Phase::kDone);
        finish();
        return;
      }
      if (now - s.last_wait_log > std::chrono::seconds(5)) {
        s.last_wait_log = now;
        MANTIS_INFO(get_logger(), "waiting for {}/set_parameters, {}/teleport, {} and publishers of "
          "/fusion/planes and /detections", params_.sim_node, params_.sim_node, params_.scan_service);
      }
      return;
    }
    if (std::chrono::duration<double>(now - s.started).count() < params_.start_delay_s) {return;}
    s.survey_started = now;
    s.enter(Phase::kSetParams);
  }
  const Job & job = s.jobs[s.job];
  switch (s.phase) {
    case Phase::kSetParams: {
        if (!s.request_sent) {
          s.c = Collected{};
          s.c.t_teleport = system_ns();
          rcl_interfaces::srv::SetParameters::Request req;
          for (const auto & [name, value] : {std::pair<std::string, int64_t>{"teleport_desk", job.desk_index},
              {"teleport_pose", job.pose}})
          {
            rcl_interfaces::msg::Parameter p;
            p.name = name;
            p.value.type = rcl_interfaces::msg::ParameterType::PARAMETER_INTEGER;
            p.value.integer_value = value;
            req.parameters.push_back(p);
          }
          s.request_sent = true;
          s.set_params->async_send_request(req, [this, id = ++s.request_id](auto future) {
              const auto res = future.get();
              State & st = *state_;
              if (id != st.request_id) {return;}
              st.reply_ok = !res->results.empty();
              st.reply_message.clear();
              for (const auto & r : res->results) {
                if (!r.successful) {
                  st.reply_ok = false;
                  st.reply_message += r.reason + "; ";
                }
              }
              st.reply_ready = true;
            });
          return;
        }
        if (!s.reply_ready) {
          if (s.in_phase_s() > 10.0) {fail_attempt("no reply from " + params_.sim_node + "/set_parameters");}
          return;
        }
        if (!s.reply_ok) {
          fail_attempt("setting teleport_desk / teleport_pose failed: " + s.reply_message);
          return;
        }
        s.enter(Phase::kTeleport);
        s.request_sent = true;
        s.send_request(*s.teleport, std_srvs::srv::Trigger::Request{});
        return;
      }
    case Phase::kTeleport: {
        if (!s.reply_ready) {
          if (s.in_phase_s() > 10.0) {fail_attempt("no reply from " + params_.sim_node + "/teleport");}
          return;
        }
        if (!s.reply_ok) {
          s.attempt = static_cast<int>(params_.scan_retries);  // a pose that is not free stays so
          fail_attempt("teleport refused: " + s.reply_message);
          return;
        }
        MANTIS_INFO(get_logger(), "scan {}/{}: {}", s.job + 1, s.jobs.size(), s.reply_message);
        s.enter(Phase::kSettle);
        return;
      }
    case Phase::kSettle: {
        if (s.in_phase_s() < params_.settle_s) {return;}
        s.c.stamp = -1;
        s.c.t_scan = system_ns();
        s.enter(Phase::kScan);
        s.request_sent = true;
        s.send_request(*s.scan, mantis_msgs::srv::Scan::Request{});
        return;
      }
    case Phase::kScan:
    case Phase::kCollect: {
        if (s.phase == Phase::kScan && s.reply_ready) {
          if (!s.reply_ok) {
            fail_attempt("scan refused: " + s.reply_message);
            return;
          }
          const auto since = s.phase_since;
          s.enter(Phase::kCollect);
          s.phase_since = since;  // the timeout counts from the scan request
        }
        Collected & c = s.c;
        const bool all = c.truth && c.image && c.detections && c.detections_3d &&
          (params_.baseline_label.empty() || c.baseline);
        if (!all && !c.detections) {
          // A detector that went away (unloaded, crashed) and came back has lost this scan's
          // scene: scan again at once instead of waiting for the timeout.
          if (count_publishers("/detections") == 0) {
            s.detector_lost = true;
          } else if (s.detector_lost) {
            s.detector_lost = false;
            fail_attempt("the detector restarted during the scan");
            return;
          }
        }
        if (!all) {
          if (s.in_phase_s() > params_.scan_timeout_s) {
            std::string missing;
            if (!c.truth) {missing += " /sim/ground_truth";}
            if (!c.image) {missing += " /camera/image_raw";}
            if (!c.detections) {missing += " /detections";}
            if (!c.detections_3d) {missing += " /detections_3d";}
            if (!params_.baseline_label.empty() && !c.baseline) {missing += " /detections_baseline";}
            fail_attempt("no" + missing + " within scan_timeout_s");
          }
          return;
        }
        c.t_all = system_ns();
        record_scan();
        next_scan();
        return;
      }
    default:
      return;
  }
}

void DeskSurvey::record_scan()
{
  State & s = *state_;
  const Job & job = s.jobs[s.job];
  const Collected & c = s.c;
  ScanRecord r;
  r.index = static_cast<int>(s.job);
  r.desk = job.desk;
  r.pose = job.pose;
  r.stamp_ns = c.stamp;
  r.ok = true;
  r.timing.sweep_s = seconds(c.t_scan, c.t_sweep_end);
  r.timing.scanner_s = seconds(c.t_sweep_end, c.t_depth);
  r.timing.fusion_s = seconds(c.t_depth, c.t_planes);
  r.timing.detection_s = seconds(c.t_planes, c.t_detections);
  r.timing.perception_s = seconds(c.t_sweep_end, c.t_detections);
  r.timing.scan_total_s = seconds(c.t_teleport, c.t_all);
  r.truth = to_truth(*c.truth, s.aliases, params_.classes, params_);
  r.detections = to_detections(*c.detections, params_.classes);
  if (c.baseline) {r.baseline = to_detections(*c.baseline, params_.classes);}

  // Map frame through TF at the scan's stamp (the robot stands still during a scan).
  const std::string & camera_frame = c.image->header.frame_id;
  std::optional<Eigen::Isometry3d> T_map_camera;
  try {
    T_map_camera = s.tf.lookup("map", camera_frame, c.stamp);
    const Eigen::Isometry3d T_map_base = s.tf.lookup("map", "base_link", c.stamp);
    r.base_x = T_map_base.translation().x();
    r.base_y = T_map_base.translation().y();
    r.base_yaw = std::atan2(T_map_base.linear()(1, 0), T_map_base.linear()(0, 0));
  } catch (const mantis::TfLookupError & e) {
    r.error = std::string("no map pose: ") + e.what();
    MANTIS_WARN(get_logger(), "scan {}: {}", s.job + 1, r.error);
  }
  if (T_map_camera) {
    const Eigen::Vector3d axis = T_map_camera->linear().col(2);
    r.camera.x = T_map_camera->translation().x();
    r.camera.y = T_map_camera->translation().y();
    r.camera.yaw = std::atan2(axis.y(), axis.x());
    if (s.info && s.info->k[0] > 0) {
      r.camera.hfov = 2.0 * std::atan(0.5 * s.info->width / s.info->k[0]);
    }
    // 3-D detections carry the index of their 2-D detection in `id`.
    std::vector<int> kept_index;  // index in c.detections->detections -> r.detections
    int k = 0;
    for (const auto & d : c.detections->detections) {
      const bool kept = !d.results.empty() &&
        std::find(params_.classes.begin(), params_.classes.end(), d.results[0].hypothesis.class_id) !=
        params_.classes.end();
      kept_index.push_back(kept ? k++ : -1);
    }
    for (const auto & d3 : c.detections_3d->detections) {
      char * end = nullptr;
      const long i = std::strtol(d3.id.c_str(), &end, 10);
      if (d3.id.empty() || *end != '\0' || i < 0 || static_cast<size_t>(i) >= kept_index.size() ||
        kept_index[static_cast<size_t>(i)] < 0)
      {
        continue;
      }
      DetectedObject & o = r.detections[static_cast<size_t>(kept_index[static_cast<size_t>(i)])];
      const auto & q = d3.bbox.center.position;
      o.p_map = *T_map_camera * Eigen::Vector3d(q.x, q.y, q.z);
      o.size = Eigen::Vector3d(d3.bbox.size.x, d3.bbox.size.y, d3.bbox.size.z);
      o.has_position = true;
      // Inventory record: extent of the camera-aligned box along the map axes.
      const Eigen::Vector3d extent = T_map_camera->linear().cwiseAbs() * o.size;
      auto rec = std::make_unique<mantis_msgs::msg::ObjectRecord>();
      rec->header.stamp = c.image->header.stamp;
      rec->header.frame_id = "map";
      rec->class_id = o.class_name;
      rec->score = o.probability;
      rec->position.x = o.p_map.x();
      rec->position.y = o.p_map.y();
      rec->position.z = o.p_map.z();
      rec->size.x = extent.x();
      rec->size.y = extent.y();
      rec->size.z = extent.z();
      const mantis_sim::Furniture * desk = s.world.find_furniture(job.desk);
      rec->room = desk ? desk->room : std::string();
      rec->desk = job.desk;
      rec->scan_index = static_cast<uint32_t>(r.index);
      s.record_pub->publish(std::move(rec));
    }
  }
  MatchParams mp;
  mp.iou_threshold = params_.iou_threshold;
  r.match = match_scan(r.detections, r.truth, mp);
  r.baseline_match = match_scan(r.baseline, r.truth, mp);

  char name[160];
  std::snprintf(name, sizeof(name), "scans/scan_%02d_%s_p%d.png", r.index, r.desk.c_str(), r.pose);
  r.image_file = name;
  try {
    write_png(annotate_scan(image_of(*c.image), r, params_.detector_label, params_.baseline_label),
      (std::filesystem::path(params_.output_dir) / r.image_file).string());
  } catch (const std::exception & e) {
    r.error += std::string(r.error.empty() ? "" : "; ") + "annotated image: " + e.what();
    MANTIS_ERROR(get_logger(), "scan {}: {}", s.job + 1, e.what());
  }
  int hits = 0, errors = 0, counted = 0;
  for (const auto & o : r.match.detections) {
    hits += o.outcome == Outcome::kHit;
    errors += o.outcome == Outcome::kFalsePositive || o.outcome == Outcome::kDuplicate;
  }
  for (const auto & t : r.truth) {counted += t.counted;}
  MANTIS_INFO(get_logger(), "scan {}/{} {} pose {}: {} objects, {} detections ({} hit, {} error); sweep "
    "{:.2f} s, after the last frame: scanner {:.3f} s, fusion {:.3f} s, detection {:.3f} s, total {:.3f} s",
    s.job + 1, s.jobs.size(), r.desk, r.pose, counted, r.detections.size(), hits, errors, r.timing.sweep_s,
    r.timing.scanner_s, r.timing.fusion_s, r.timing.detection_s, r.timing.perception_s);
  s.report.scans.push_back(std::move(r));
}

void DeskSurvey::finish()
{
  State & s = *state_;
  s.report.survey_wall_s = std::chrono::duration<double>(Clock::now() - s.survey_started).count();
  s.report.peak_rss_mb = peak_rss_mb();
  const std::filesystem::path out(params_.output_dir);
  std::string failure;
  try {
    s.report.map_file = "map.png";
    MapFigureParams mp;
    mp.pixels_per_metre = params_.map_pixels_per_metre;
    write_png(draw_map(s.world, s.report, mp), (out / s.report.map_file).string());
  } catch (const std::exception & e) {
    failure = e.what();
    MANTIS_ERROR(get_logger(), "map figure: {}", e.what());
  }
  const std::string report_path = (out / "report.json").string();
  try {
    write_report(s.report, report_path);
  } catch (const std::exception & e) {
    failure = e.what();
    MANTIS_ERROR(get_logger(), "{}", e.what());
  }
  const TimingSummary t = timing_summary(s.report);
  std::ostringstream text;
  text << "\nDesk survey of " << s.report.office << " (" << s.report.scans.size() << " scans, " << t.scans
       << " complete)\n\n"
       << format_table("3-D detector (" + s.report.detector + ")", detector_table(s.report)) << "\n";
  if (!s.report.baseline_detector.empty()) {
    text << format_table("2-D only (" + s.report.baseline_detector + ")", baseline_table(s.report)) << "\n";
  }
  char line[400];
  std::snprintf(line, sizeof(line),
    "per scan (mean / max) [s]: sweep %.2f / %.2f, scanner %.3f / %.3f, fusion %.3f / %.3f, detection "
    "%.3f / %.3f; after the last stripe frame %.3f / %.3f (target <= 0.5); scan total %.2f / %.2f\n"
    "survey %.1f s, peak RSS %.0f MB\n", t.mean.sweep_s, t.max.sweep_s, t.mean.scanner_s, t.max.scanner_s,
    t.mean.fusion_s, t.max.fusion_s, t.mean.detection_s, t.max.detection_s, t.mean.perception_s,
    t.max.perception_s, t.mean.scan_total_s, t.max.scan_total_s, s.report.survey_wall_s, s.report.peak_rss_mb);
  text << line << "outputs: " << report_path << ", " << (out / "map.png").string() << ", "
       << (out / "scans").string() << "/\n";
  std::cout << text.str() << std::flush;
  auto msg = std::make_unique<std_msgs::msg::String>();
  msg->data = failure.empty() ? report_path : "failed: " + failure;
  s.done_pub->publish(std::move(msg));
  if (params_.shutdown_when_done) {
    MANTIS_INFO(get_logger(), "survey done; shutting the container down (shutdown_when_done)");
    get_context()->shutdown("desk survey done");
  }
}

}  // namespace mantis_inventory

MANTIS_REGISTER_COMPONENT(mantis_inventory::DeskSurvey)
