#include "mantis_runtime/executor.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

#include "mantis_runtime/node.hpp"

namespace mantis {

namespace {
constexpr std::chrono::microseconds kMaxWaitSpin{1'000'000};

// MANTIS_EXECUTOR_SPIN_US: microseconds, 0..1000000; unset or empty: 0.
std::chrono::microseconds wait_spin_from_environment() {
  const char* v = std::getenv("MANTIS_EXECUTOR_SPIN_US");
  if (v == nullptr || *v == '\0') return std::chrono::microseconds(0);
  char* end = nullptr;
  errno = 0;
  const long long us = std::strtoll(v, &end, 10);
  if (errno != 0 || end == v || *end != '\0' || us < 0 || us > kMaxWaitSpin.count()) {
    throw std::invalid_argument(std::string("MANTIS_EXECUTOR_SPIN_US='") + v +
                                "': expected an integer number of microseconds in 0.." +
                                std::to_string(kMaxWaitSpin.count()));
  }
  return std::chrono::microseconds(us);
}
}  // namespace

Executor::Executor(std::shared_ptr<Context> context)
    : context_(context ? std::move(context) : default_context()),
      waker_(std::make_shared<detail::Waker>()) {
  waker_->set_spin(wait_spin_from_environment());
  context_->add_waker(waker_);
}

void Executor::set_wait_spin(std::chrono::microseconds spin) {
  if (spin.count() < 0 || spin > kMaxWaitSpin) {
    throw std::invalid_argument("Executor::set_wait_spin: " + std::to_string(spin.count()) +
                                " us is outside 0.." + std::to_string(kMaxWaitSpin.count()));
  }
  waker_->set_spin(spin);
}

std::chrono::microseconds Executor::wait_spin() const {
  return std::chrono::duration_cast<std::chrono::microseconds>(waker_->spin());
}

Executor::~Executor() {
  std::lock_guard lock(pick_mutex_);
  for (auto& w : nodes_) {
    if (auto n = w.lock()) n->detach(waker_.get());
  }
}

void Executor::add_node(Node& node) {
  const auto& base = node.base();
  base->attach(waker_);
  if (base->context_ptr() != context_) base->context().add_waker(waker_);
  {
    std::lock_guard lock(pick_mutex_);
    nodes_.push_back(base);
  }
  waker_->notify();
}

void Executor::remove_node(Node& node) {
  const auto& base = node.base();
  {
    std::lock_guard lock(pick_mutex_);
    std::erase_if(nodes_, [&](const std::weak_ptr<detail::NodeBase>& w) {
      auto n = w.lock();
      return !n || n == base;
    });
  }
  base->detach(waker_.get());
  base->wait_idle();
}

std::shared_ptr<detail::Executable> Executor::pick(std::optional<detail::SteadyTime>& next_timer) {
  std::lock_guard lock(pick_mutex_);
  scratch_.clear();
  bool expired = false;
  for (auto& w : nodes_) {
    if (auto n = w.lock()) {
      n->collect(scratch_);
    } else {
      expired = true;
    }
  }
  if (expired) {
    std::erase_if(nodes_, [](const std::weak_ptr<detail::NodeBase>& w) { return w.expired(); });
  }
  const std::size_t n = scratch_.size();
  std::shared_ptr<detail::Executable> chosen;
  // Rotate the starting point so that a busy entity cannot starve the others.
  for (std::size_t k = 0; k < n && !chosen; ++k) {
    auto& e = scratch_[(rotation_ + k) % n];
    CallbackGroup& g = *e->callback_group();
    if (!g.try_enter()) continue;
    if (e->try_claim()) {
      chosen = e;
      rotation_ = (rotation_ + k + 1) % std::max<std::size_t>(n, 1);
    } else {
      g.leave();
    }
  }
  if (!chosen) {
    for (auto& e : scratch_) {
      if (auto d = e->next_deadline(); d && (!next_timer || *d < *next_timer)) next_timer = d;
    }
  }
  scratch_.clear();
  return chosen;
}

void Executor::execute(const std::shared_ptr<detail::Executable>& e) {
  detail::NodeBase& node = e->node();
  node.enter_callback();
  try {
    e->execute();
  } catch (const std::exception& ex) {
    node.count_exception();
    MANTIS_ERROR(node.logger(), "callback of node '{}' threw: {}", node.fqn(), ex.what());
  }
  node.leave_callback();
  e->callback_group()->leave();
  // Another thread may be waiting for this group.
  if (multi_threaded_) waker_->notify();
}

bool Executor::run_one(std::optional<detail::SteadyTime> deadline, bool wait) {
  while (true) {
    if (!context_->ok() || canceled_.load()) return false;
    waker_->clear();
    std::optional<detail::SteadyTime> next_timer;
    if (auto e = pick(next_timer)) {
      // More may be ready: let another thread look while this one runs.
      if (multi_threaded_) waker_->notify();
      execute(e);
      return true;
    }
    if (!wait) return false;
    const auto now = std::chrono::steady_clock::now();
    if (deadline && now >= *deadline) return false;
    std::optional<detail::SteadyTime> until = deadline;
    if (next_timer && (!until || *next_timer < *until)) until = next_timer;
    waker_->wait(until);
  }
}

namespace {
// Start of spin(): the cancel flag is cleared before is_spinning() turns true, so a cancel()
// issued once is_spinning() is true always stops this spin (clearing it afterwards lost a
// cancel() that came in between).
void begin_spin(std::atomic<bool>& spinning, std::atomic<bool>& canceled) {
  if (spinning.load()) throw std::runtime_error("Executor::spin: already spinning");
  canceled.store(false);
  if (spinning.exchange(true)) throw std::runtime_error("Executor::spin: already spinning");
}
}  // namespace

void Executor::spin() {
  begin_spin(spinning_, canceled_);
  while (context_->ok() && !canceled_.load()) run_one(std::nullopt, true);
  spinning_.store(false);
}

void Executor::spin_some(std::chrono::nanoseconds max_duration) {
  const auto start = std::chrono::steady_clock::now();
  while (context_->ok()) {
    if (max_duration > std::chrono::nanoseconds(0) &&
        std::chrono::steady_clock::now() - start >= max_duration) {
      break;
    }
    if (!run_one(std::nullopt, false)) break;
  }
}

bool Executor::spin_once(std::chrono::nanoseconds timeout) {
  if (timeout < std::chrono::nanoseconds(0)) return run_one(std::nullopt, true);
  return run_one(std::chrono::steady_clock::now() + timeout, true);
}

void Executor::cancel() {
  canceled_.store(true);
  waker_->notify();
}

MultiThreadedExecutor::MultiThreadedExecutor(std::size_t n_threads, std::shared_ptr<Context> context)
    : Executor(std::move(context)),
      n_threads_(n_threads != 0 ? n_threads
                                : std::max<std::size_t>(2, std::thread::hardware_concurrency())) {
  multi_threaded_ = n_threads_ > 1;
}

void MultiThreadedExecutor::spin() {
  begin_spin(spinning_, canceled_);
  std::vector<std::thread> threads;
  auto loop = [this] {
    while (context_->ok() && !canceled_.load()) run_one(std::nullopt, true);
  };
  for (std::size_t i = 1; i < n_threads_; ++i) threads.emplace_back(loop);
  loop();
  for (auto& t : threads) t.join();
  spinning_.store(false);
}

void spin(Node& node) {
  SingleThreadedExecutor exec(node.get_context());
  exec.add_node(node);
  exec.spin();
  exec.remove_node(node);
}
void spin(const std::shared_ptr<Node>& node) { spin(*node); }

void spin_some(Node& node) {
  SingleThreadedExecutor exec(node.get_context());
  exec.add_node(node);
  exec.spin_some();
  exec.remove_node(node);
}
void spin_some(const std::shared_ptr<Node>& node) { spin_some(*node); }

}  // namespace mantis
