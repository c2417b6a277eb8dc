// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_runtime/tf_buffer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace mantis
{
namespace
{

int64_t stamp_ns(const builtin_interfaces::msg::Time & t)
{
  return static_cast<int64_t>(t.sec) * 1000000000LL + static_cast<int64_t>(t.nanosec);
}

builtin_interfaces::msg::Time to_time(int64_t ns)
{
  builtin_interfaces::msg::Time t;
  t.sec = static_cast<int32_t>(ns / 1000000000LL);
  t.nanosec = static_cast<uint32_t>(ns % 1000000000LL);
  return t;
}

std::string seconds(int64_t ns)
{
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.6f", static_cast<double>(ns) * 1e-9);
  return buf;
}

}  // namespace

Eigen::Isometry3d to_eigen(const geometry_msgs::msg::Transform & t)
{
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z)
    .normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  return T;
}

geometry_msgs::msg::Transform to_msg(const Eigen::Isometry3d & T)
{
  geometry_msgs::msg::Transform t;
  const Eigen::Quaterniond q(T.rotation());
  t.translation.x = T.translation().x();
  t.translation.y = T.translation().y();
  t.translation.z = T.translation().z();
  t.rotation.x = q.x();
  t.rotation.y = q.y();
  t.rotation.z = q.z();
  t.rotation.w = q.w();
  return t;
}

TfBuffer::TfBuffer(std::chrono::nanoseconds cache_time)
: cache_time_(cache_time) {}

void TfBuffer::set_transform(const geometry_msgs::msg::TransformStamped & t, bool is_static)
{
  const std::string & parent = t.header.frame_id;
  const std::string & child = t.child_frame_id;
  const std::string what = "transform " + parent + " -> " + child;
  if (parent.empty() || child.empty()) {
    throw std::invalid_argument(what + ": frame ids must not be empty");
  }
  if (parent == child) {throw std::invalid_argument(what + ": a frame cannot be its own parent");}
  const auto & tr = t.transform.translation;
  const auto & r = t.transform.rotation;
  for (double v : {tr.x, tr.y, tr.z, r.x, r.y, r.z, r.w}) {
    if (!std::isfinite(v)) {throw std::invalid_argument(what + ": non-finite value");}
  }
  Eigen::Quaterniond q(r.w, r.x, r.y, r.z);
  if (q.norm() < 1e-9) {throw std::invalid_argument(what + ": zero quaternion");}
  q.normalize();

  std::lock_guard<std::mutex> lock(mutex_);
  Frame & f = frames_[child];
  if (f.parent != parent) {   // re-parenting (or a new frame) starts a fresh history
    f.samples.clear();
  }
  f.parent = parent;
  f.is_static = is_static;
  Sample s{is_static ? 0 : stamp_ns(t.header.stamp), Eigen::Vector3d(tr.x, tr.y, tr.z), q};
  if (is_static) {
    f.samples.assign(1, s);
    return;
  }
  auto it = std::lower_bound(f.samples.begin(), f.samples.end(), s.stamp,
      [](const Sample & a, int64_t b) {return a.stamp < b;});
  if (it != f.samples.end() && it->stamp == s.stamp) {
    *it = s;
  } else {
    f.samples.insert(it, s);
  }
  const int64_t newest = f.samples.back().stamp;
  const int64_t horizon = newest - cache_time_.count();
  while (f.samples.size() > 1 && f.samples.front().stamp < horizon) {
    f.samples.erase(f.samples.begin());
  }
}

Eigen::Isometry3d TfBuffer::edge(const std::string & frame, const Frame & f, int64_t time,
  const std::string & target, const std::string & source) const
{
  auto make = [](const Eigen::Vector3d & p, const Eigen::Quaterniond & q) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = q.toRotationMatrix();
      T.translation() = p;
      return T;
    };
  if (f.is_static || f.samples.size() == 1) {
    if (!f.is_static && time != f.samples.front().stamp) {
      throw TfLookupError("Lookup would require extrapolation at time " + seconds(time) +
              ", but only time " + seconds(f.samples.front().stamp) + " is in the buffer for " +
              f.parent + " -> " + frame + ", when looking up transform from frame [" + source +
              "] to frame [" + target + "]");
    }
    return make(f.samples.front().translation, f.samples.front().rotation);
  }
  const int64_t first = f.samples.front().stamp;
  const int64_t last = f.samples.back().stamp;
  if (time > last) {
    throw TfLookupError("Lookup would require extrapolation into the future. Requested time " +
            seconds(time) + " but the latest data is at time " + seconds(last) + " (" + f.parent +
            " -> " + frame + "), when looking up transform from frame [" + source +
            "] to frame [" + target + "]");
  }
  if (time < first) {
    throw TfLookupError("Lookup would require extrapolation into the past. Requested time " +
            seconds(time) + " but the earliest data is at time " + seconds(first) + " (" +
            f.parent + " -> " + frame + "), when looking up transform from frame [" + source +
            "] to frame [" + target + "]");
  }
  auto hi = std::lower_bound(f.samples.begin(), f.samples.end(), time,
      [](const Sample & a, int64_t b) {return a.stamp < b;});
  if (hi->stamp == time) {return make(hi->translation, hi->rotation);}
  auto lo = hi - 1;
  const double a = static_cast<double>(time - lo->stamp) / static_cast<double>(hi->stamp - lo->stamp);
  return make(lo->translation + a * (hi->translation - lo->translation),
           lo->rotation.slerp(a, hi->rotation));
}

std::vector<std::string> TfBuffer::chain_to_root(const std::string & frame) const
{
  std::vector<std::string> chain{frame};
  std::set<std::string> seen{frame};
  auto it = frames_.find(frame);
  while (it != frames_.end()) {
    const std::string & parent = it->second.parent;
    if (!seen.insert(parent).second) {break;}   // a loop: stop (cannot be a tree)
    chain.push_back(parent);
    it = frames_.find(parent);
  }
  return chain;
}

int64_t TfBuffer::latest_common_time(const std::vector<std::string> & a, std::size_t a_len,
  const std::vector<std::string> & b, std::size_t b_len) const
{
  int64_t latest = std::numeric_limits<int64_t>::max();
  bool any_dynamic = false;
  auto visit = [&](const std::vector<std::string> & chain, std::size_t len) {
      for (std::size_t i = 0; i < len; ++i) {
        const Frame & f = frames_.at(chain[i]);
        if (!f.is_static) {
          latest = std::min(latest, f.samples.back().stamp);
          any_dynamic = true;
        }
      }
    };
  visit(a, a_len);
  visit(b, b_len);
  return any_dynamic ? latest : 0;
}

Eigen::Isometry3d TfBuffer::lookup(const std::string & target, const std::string & source,
  int64_t time_ns) const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return lookup_locked(target, source, time_ns, nullptr);
}

Eigen::Isometry3d TfBuffer::lookup_locked(const std::string & target, const std::string & source,
  int64_t time_ns, int64_t * used) const
{
  if (used) {*used = time_ns;}
  auto known = [this](const std::string & f) {
      if (frames_.count(f)) {return true;}
      for (const auto & [child, frame] : frames_) {
        if (frame.parent == f) {return true;}
      }
      return false;
    };
  for (const std::string * f : {&target, &source}) {
    if (!known(*f)) {
      throw TfLookupError("\"" + *f + "\" passed to lookupTransform argument " +
              (f == &target ? "target_frame" : "source_frame") + " does not exist. ");
    }
  }
  if (target == source) {return Eigen::Isometry3d::Identity();}
  const std::vector<std::string> up_s = chain_to_root(source);
  const std::vector<std::string> up_t = chain_to_root(target);
  // Lowest common ancestor: first frame of up_s that is also in up_t.
  std::size_t is = 0, it = 0;
  bool found = false;
  for (is = 0; is < up_s.size() && !found; ++is) {
    for (it = 0; it < up_t.size(); ++it) {
      if (up_s[is] == up_t[it]) {found = true; break;}
    }
    if (found) {break;}
  }
  if (!found) {
    throw TfLookupError("Could not find a connection between '" + target + "' and '" + source +
            "' because they are not part of the same tree. Tf has two or more unconnected trees.");
  }
  const int64_t t = time_ns != 0 ? time_ns : latest_common_time(up_s, is, up_t, it);
  if (used) {*used = t;}
  // T_ancestor_source = product of edges up from source; likewise for target.
  Eigen::Isometry3d T_anc_src = Eigen::Isometry3d::Identity();
  for (std::size_t i = is; i-- > 0;) {
    T_anc_src = T_anc_src * edge(up_s[i], frames_.at(up_s[i]), t, target, source);
  }
  Eigen::Isometry3d T_anc_tgt = Eigen::Isometry3d::Identity();
  for (std::size_t i = it; i-- > 0;) {
    T_anc_tgt = T_anc_tgt * edge(up_t[i], frames_.at(up_t[i]), t, target, source);
  }
  return T_anc_tgt.inverse() * T_anc_src;
}

geometry_msgs::msg::TransformStamped TfBuffer::lookup_transform(const std::string & target,
  const std::string & source, int64_t time_ns) const
{
  int64_t used = time_ns;
  geometry_msgs::msg::TransformStamped out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    out.transform = to_msg(lookup_locked(target, source, time_ns, &used));
  }
  out.header.frame_id = target;
  out.header.stamp = to_time(used);
  out.child_frame_id = source;
  return out;
}

bool TfBuffer::can_transform(const std::string & target, const std::string & source,
  int64_t time_ns, std::string * why) const
{
  try {
    (void)lookup(target, source, time_ns);
    return true;
  } catch (const TfLookupError & e) {
    if (why) {*why = e.what();}
    return false;
  }
}

std::vector<std::string> TfBuffer::frames() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  std::set<std::string> all;
  for (const auto & [child, f] : frames_) {
    all.insert(child);
    all.insert(f.parent);
  }
  return {all.begin(), all.end()};
}

void TfBuffer::clear()
{
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = frames_.begin(); it != frames_.end();) {
    if (!it->second.is_static) {
      it = frames_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace mantis
