#include "mantis_runtime/context.hpp"

#include <unistd.h>

#include <csignal>
#include <stdexcept>
#include <thread>

#include "mantis_rmw/loader.hpp"
#include "mantis_rmw/middleware.hpp"
#include "mantis_runtime/detail/core.hpp"
#include "mantis_runtime/detail/intra_process.hpp"
#include "mantis_runtime/graph.hpp"

namespace mantis {
namespace {

std::mutex g_mutex;
std::vector<std::weak_ptr<Context>> g_contexts;  // for signal-driven shutdown
std::shared_ptr<Context> g_default;
int g_signal_pipe[2] = {-1, -1};

void on_signal(int sig) {
  const unsigned char b = static_cast<unsigned char>(sig);
  if (g_signal_pipe[1] >= 0) {
    [[maybe_unused]] auto n = ::write(g_signal_pipe[1], &b, 1);
  }
}

// Signal handlers only write a byte; this thread does the shutdown, which
// locks mutexes and notifies condition variables (not async-signal-safe).
void install_signal_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (::pipe(g_signal_pipe) != 0) return;
    std::thread([] {
      unsigned char b = 0;
      while (::read(g_signal_pipe[0], &b, 1) == 1) {
        std::vector<std::shared_ptr<Context>> live;
        {
          std::lock_guard lock(g_mutex);
          for (auto& w : g_contexts) {
            if (auto c = w.lock()) live.push_back(std::move(c));
          }
        }
        for (auto& c : live) c->shutdown(b == SIGINT ? "SIGINT" : "SIGTERM");
      }
    }).detach();
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
  });
}

}  // namespace

std::shared_ptr<Context> Context::make(const std::vector<std::string>& args,
                                       const InitOptions& options) {
  std::shared_ptr<Context> c(new Context());
  c->arguments_ = parse_ros_arguments(args);
  if (c->arguments_.log_level) set_default_log_level(log_severity_from_string(*c->arguments_.log_level));
  c->domain_id_ = options.domain_id ? *options.domain_id : rmw::domain_id_from_environment();
  rmw::ParticipantOptions po = rmw::ParticipantOptions::from_environment();
  if (options.localhost_only) po.localhost_only = *options.localhost_only;
  // The participant's enclave: its USER_DATA "enclave=<e>;" and, with DDS
  // Security on, the keystore's enclaves/<e> (mantis_rmw/security.hpp).
  if (c->arguments_.enclave) po.enclave = *c->arguments_.enclave;
  c->enclave_ = po.enclave;
  c->participant_ = rmw::load_middleware().create_participant(c->domain_id_, po);
  c->intra_process_ = std::make_unique<detail::IntraProcessManager>();
  c->graph_ = std::make_unique<detail::GraphCache>(*c->participant_);
  c->graph_->start();
  std::lock_guard lock(g_mutex);
  std::erase_if(g_contexts, [](const std::weak_ptr<Context>& w) { return w.expired(); });
  g_contexts.push_back(c);
  return c;
}

Context::~Context() {
  if (graph_) graph_->stop();
}

bool Context::ok() const {
  std::lock_guard lock(mutex_);
  return ok_;
}

const std::string& Context::shutdown_reason() const {
  std::lock_guard lock(mutex_);
  return shutdown_reason_;
}

void Context::shutdown(const std::string& reason) {
  {
    std::lock_guard lock(mutex_);
    if (!ok_) return;
    ok_ = false;
    shutdown_reason_ = reason;
  }
  wake_all();
}

void Context::wake_all() {
  std::vector<std::shared_ptr<detail::Waker>> live;
  {
    std::lock_guard lock(mutex_);
    for (auto& w : wakers_) {
      if (auto s = w.lock()) live.push_back(std::move(s));
    }
  }
  for (auto& w : live) w->notify();
}

void Context::add_waker(const std::shared_ptr<detail::Waker>& waker) {
  std::lock_guard lock(mutex_);
  std::erase_if(wakers_, [](const std::weak_ptr<detail::Waker>& w) { return w.expired(); });
  wakers_.push_back(waker);
}

bool Context::sleep_for(std::chrono::nanoseconds d) {
  auto w = std::make_shared<detail::Waker>();
  add_waker(w);
  const auto deadline = std::chrono::steady_clock::now() + d;
  while (ok() && std::chrono::steady_clock::now() < deadline) w->wait(deadline);
  return ok();
}

std::shared_ptr<Context> init(int argc, const char* const* argv, const InitOptions& options) {
  std::vector<std::string> args(argv, argv + argc);
  {
    std::lock_guard lock(g_mutex);
    if (g_default && g_default->ok()) {
      throw std::logic_error("mantis::init: the default context is already initialised");
    }
  }
  auto c = Context::make(args, options);
  if (options.install_signal_handlers) install_signal_handlers();
  std::lock_guard lock(g_mutex);
  g_default = c;
  return c;
}

std::shared_ptr<Context> default_context() {
  {
    std::lock_guard lock(g_mutex);
    if (g_default) return g_default;
  }
  auto c = Context::make({});
  std::lock_guard lock(g_mutex);
  if (!g_default) g_default = c;
  return g_default;
}

bool ok() {
  std::lock_guard lock(g_mutex);
  return g_default && g_default->ok();
}

void shutdown() {
  std::shared_ptr<Context> c;
  {
    std::lock_guard lock(g_mutex);
    c = g_default;
  }
  if (c) c->shutdown();
}

}  // namespace mantis
