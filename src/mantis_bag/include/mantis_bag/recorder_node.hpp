#pragma once
/// @file
/// The recorder as a composable component (`mantis_bag::RecorderNode`, library
/// `mantis_bag_recorder_component`), so a container records its own topics in process.
/// Parameters: `uri` (bag directory; default rosbag2_<UTC time>), `topics` (string array),
/// `all` (bool), `regex` (string), `exclude` (string array), `compression` ("", "zstd", "lz4"),
/// `max_bag_size` (bytes), `max_bag_duration` (seconds), `background_writer` (bool: write and
/// compress on the recorder's own thread), `writer_nice` (0..19, that thread's nice increment),
/// `writer_idle` (bool, SCHED_IDLE for it), `max_queued_mb` (its queue's limit, default 256; see
/// RecorderOptions). The bag is closed when the node is destroyed (container unload or shutdown);
/// a background writer first writes everything it has queued.

#include <memory>

#include "mantis_bag/recorder.hpp"
#include "mantis_runtime/node.hpp"
#include "mantis_runtime/node_options.hpp"

namespace mantis_bag
{

class RecorderNode : public mantis::Node
{
public:
  explicit RecorderNode(const mantis::NodeOptions & options);
  ~RecorderNode() override;

  Recorder & recorder() {return *recorder_;}

private:
  std::unique_ptr<Recorder> recorder_;
};

}  // namespace mantis_bag
