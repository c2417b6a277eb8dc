#include <algorithm>
#include <stdexcept>

#include "mantis_runtime/clock.hpp"
#include "mantis_runtime/detail/core.hpp"
#include "mantis_runtime/detail/intra_process.hpp"
#include "mantis_runtime/graph.hpp"

namespace mantis::detail {

std::int64_t system_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Executable::Executable(std::shared_ptr<NodeBase> node, std::shared_ptr<CallbackGroup> group)
    : node_(std::move(node)), group_(std::move(group)) {
  if (!group_) group_ = node_->default_group();
}

NodeBase::NodeBase(std::shared_ptr<Context> context, std::string name, std::string ns,
                   std::vector<RemapRule> remaps, bool use_intra_process)
    : context_(std::move(context)),
      name_(std::move(name)),
      ns_(std::move(ns)),
      fqn_(fully_qualified_node_name(ns_, name_)),
      remaps_(std::move(remaps)),
      use_intra_process_(use_intra_process),
      logger_("mantis"),
      default_group_(std::make_shared<CallbackGroup>(CallbackGroupType::MutuallyExclusive)) {
  std::string logger_name = fqn_.substr(1);
  std::replace(logger_name.begin(), logger_name.end(), '/', '.');
  logger_ = Logger(logger_name);
  clock = std::make_shared<Clock>(ClockType::ros_time);
  graph_id_ = context_->graph().add_node(ns_, name_);
}

NodeBase::~NodeBase() { context_->graph().remove_node(graph_id_); }

std::string NodeBase::resolve(const std::string& name, std::string_view what) const {
  const std::string expanded = expand_topic_name(name, name_, ns_, what);
  return apply_remaps(expanded, remaps_, name_, ns_);
}

void NodeBase::add_executable(const std::shared_ptr<Executable>& e) {
  {
    std::lock_guard lock(mutex_);
    std::erase_if(executables_, [](const std::weak_ptr<Executable>& w) { return w.expired(); });
    executables_.push_back(e);
  }
  notify();
}

void NodeBase::collect(std::vector<std::shared_ptr<Executable>>& out) {
  if (closing_.load()) return;
  std::lock_guard lock(mutex_);
  bool expired = false;
  for (auto& w : executables_) {
    if (auto s = w.lock()) {
      out.push_back(std::move(s));
    } else {
      expired = true;
    }
  }
  if (expired) {
    std::erase_if(executables_, [](const std::weak_ptr<Executable>& w) { return w.expired(); });
  }
}

void NodeBase::notify() {
  std::shared_ptr<Waker> w;
  {
    std::lock_guard lock(mutex_);
    w = waker_.lock();
  }
  if (w) w->notify();
}

void NodeBase::attach(const std::shared_ptr<Waker>& waker) {
  std::lock_guard lock(mutex_);
  if (attached_ && !waker_.expired()) {
    throw std::runtime_error("node '" + fqn_ + "' has already been added to an executor");
  }
  waker_ = waker;
  attached_ = true;
}

void NodeBase::detach(const Waker* waker) {
  std::lock_guard lock(mutex_);
  if (waker_.lock().get() == waker) {
    waker_.reset();
    attached_ = false;
  }
}

void NodeBase::enter_callback() {
  std::lock_guard lock(idle_mutex_);
  ++in_flight_;
  running_threads_.push_back(std::this_thread::get_id());
}

void NodeBase::leave_callback() {
  {
    std::lock_guard lock(idle_mutex_);
    --in_flight_;
    auto it = std::find(running_threads_.begin(), running_threads_.end(), std::this_thread::get_id());
    if (it != running_threads_.end()) running_threads_.erase(it);
  }
  idle_cv_.notify_all();
}

void NodeBase::wait_idle() {
  std::unique_lock lock(idle_mutex_);
  const auto me = std::this_thread::get_id();
  idle_cv_.wait(lock, [&] {
    const auto mine = std::count(running_threads_.begin(), running_threads_.end(), me);
    return in_flight_ - mine == 0;
  });
}

void NodeBase::add_endpoint(const rmw::Gid& gid, bool is_writer) {
  context_->graph().add_endpoint(graph_id_, gid, is_writer);
}
void NodeBase::remove_endpoint(const rmw::Gid& gid) {
  context_->graph().remove_endpoint(graph_id_, gid);
}

// ---------------------------------------------------------------- intra-process

bool ipc_compatible(const rmw::QosProfile& offered, const rmw::QosProfile& requested) {
  if (offered.reliability == rmw::Reliability::best_effort &&
      requested.reliability == rmw::Reliability::reliable) {
    return false;
  }
  if (offered.durability == rmw::Durability::volatile_ &&
      requested.durability == rmw::Durability::transient_local) {
    return false;
  }
  return true;
}

void IpcTopic::subscriptions(const mantis_interfaces::TypeInfo* type, const rmw::QosProfile& qos,
                             std::vector<std::shared_ptr<IpcSubscriptionBase>>& out) const {
  std::lock_guard lock(mutex_);
  for (const auto& w : subs_) {
    auto s = w.lock();
    if (!s) continue;
    if (type != nullptr && s->ipc_type() != type) continue;
    if (!ipc_compatible(qos, s->ipc_qos())) continue;
    out.push_back(std::move(s));
  }
}

void IpcTopic::add_subscription(const std::shared_ptr<IpcSubscriptionBase>& sub) {
  std::lock_guard lock(mutex_);
  std::erase_if(subs_, [](const std::weak_ptr<IpcSubscriptionBase>& w) { return w.expired(); });
  subs_.push_back(sub);
  if (sub->ipc_qos().durability == rmw::Durability::transient_local) {
    for (IpcPublisherBase* p : publishers_) {
      if (p->ipc_type() == sub->ipc_type() && ipc_compatible(p->ipc_qos(), sub->ipc_qos())) {
        p->replay_to(*sub);
      }
    }
  }
}

void IpcTopic::remove_subscription(const IpcSubscriptionBase* sub) {
  std::lock_guard lock(mutex_);
  std::erase_if(subs_, [sub](const std::weak_ptr<IpcSubscriptionBase>& w) {
    auto s = w.lock();
    return !s || s.get() == sub;
  });
}

void IpcTopic::add_publisher(IpcPublisherBase* pub) {
  std::lock_guard lock(mutex_);
  publishers_.push_back(pub);
}

void IpcTopic::remove_publisher(IpcPublisherBase* pub) {
  std::lock_guard lock(mutex_);
  std::erase(publishers_, pub);
}

std::size_t IpcTopic::subscription_count() const {
  std::lock_guard lock(mutex_);
  std::size_t n = 0;
  for (const auto& w : subs_) n += w.expired() ? 0 : 1;
  return n;
}

std::shared_ptr<IpcTopic> IntraProcessManager::topic(const std::string& fq_name) {
  std::lock_guard lock(mutex_);
  auto& t = topics_[fq_name];
  if (!t) t = std::make_shared<IpcTopic>(fq_name);
  return t;
}

}  // namespace mantis::detail
