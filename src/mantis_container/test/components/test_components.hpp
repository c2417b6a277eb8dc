// Copyright 2026 Mantis developers. Apache-2.0.
// Components used by the container tests.
#ifndef TEST_COMPONENTS_HPP_
#define TEST_COMPONENTS_HPP_

#include <atomic>
#include <memory>

#include "mantis_runtime/node.hpp"
#include "sensor_msgs/msg/image.hpp"

namespace mantis_container_test
{

/// What the components saw, for in-process assertions.
struct Probe
{
  std::atomic<const void *> last_published{nullptr};
  std::atomic<const void *> last_received{nullptr};
  std::atomic<int> received{0};
  std::atomic<int> live_listeners{0};
  std::atomic<bool> blocked{false};   ///< a Blocker is inside its callback
  std::atomic<bool> release{false};   ///< lets a Blocker's callback return
};
Probe & probe();

/// Publishes a `size`-byte mono8 image on `image` every `period_ms` (unique_ptr hand-over).
class Talker : public mantis::Node
{
public:
  explicit Talker(const mantis::NodeOptions & options);

private:
  std::shared_ptr<mantis::Publisher<sensor_msgs::msg::Image>> pub_;
  std::shared_ptr<mantis::TimerBase> timer_;
};

/// Subscribes to `image` (shared_ptr<const Image>) and records what arrives.
class Listener : public mantis::Node
{
public:
  explicit Listener(const mantis::NodeOptions & options);
  ~Listener() override;

private:
  std::shared_ptr<mantis::Subscription<sensor_msgs::msg::Image>> sub_;
};

/// Its constructor throws, as a component with missing hardware would.
class Throwing : public mantis::Node
{
public:
  explicit Throwing(const mantis::NodeOptions & options);
};

/// A timer callback that throws every time.
class BadCallback : public mantis::Node
{
public:
  explicit BadCallback(const mantis::NodeOptions & options);

private:
  std::shared_ptr<mantis::TimerBase> timer_;
};

/// A timer callback that does not return until probe().release is set, as a component stuck
/// on a device read would; the isolated container keeps its neighbours running.
class Blocker : public mantis::Node
{
public:
  explicit Blocker(const mantis::NodeOptions & options);

private:
  std::shared_ptr<mantis::TimerBase> timer_;
};

}  // namespace mantis_container_test

#endif  // TEST_COMPONENTS_HPP_
