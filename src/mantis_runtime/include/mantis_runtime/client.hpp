// Service clients: async_send_request returns a future that the executor
// spinning the client's node completes.
//
//   auto client = node->create_client<std_srvs::srv::SetBool>("enable");
//   if (!client->wait_for_service(2s)) ...;
//   auto future = client->async_send_request(std::make_shared<SetBool::Request>());
//   if (executor.spin_until_future_complete(future, 1s) == mantis::FutureReturnCode::SUCCESS) ...
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mantis_interfaces/serialization.hpp"
#include "mantis_rmw/middleware.hpp"
#include "mantis_runtime/detail/core.hpp"
#include "mantis_runtime/qos.hpp"
#include "mantis_runtime/service.hpp"

namespace mantis {

class ClientBase : public detail::Executable {
 public:
  ClientBase(std::shared_ptr<detail::NodeBase> node, const std::string& service_name,
             const mantis_interfaces::ServiceInfo& info, const QoS& qos,
             std::shared_ptr<CallbackGroup> group);
  ~ClientBase() override;

  const std::string& get_service_name() const { return name_; }
  /// A server is matched on both the request and the reply topic.
  bool service_is_ready() const;
  /// Waits until service_is_ready(); false on timeout or shutdown. The first
  /// time it succeeds it waits 50 ms more (within the timeout) so that the
  /// server's side of discovery catches up and the first request is not lost.
  bool wait_for_service(std::chrono::nanoseconds timeout = std::chrono::nanoseconds(-1));
  /// The 64-bit id in the request header (from the request writer's GUID).
  std::uint64_t client_guid() const { return guid_; }

  bool try_claim() override;
  void execute() override;

 protected:
  /// Serialises with `serialize(req, bytes, 16)` first, then calls this.
  /// Throws std::runtime_error when the DDS write fails.
  std::int64_t send(std::vector<std::uint8_t>& bytes);
  virtual void handle_reply(std::int64_t sequence, const std::uint8_t* data, std::size_t size) = 0;

  std::string name_;
  const mantis_interfaces::ServiceInfo* info_;
  std::unique_ptr<rmw::Writer> request_writer_;
  std::unique_ptr<rmw::Reader> reply_reader_;
  std::uint64_t guid_ = 0;
  std::atomic<std::int64_t> sequence_{0};
  std::atomic<bool> ready_{true};
  std::atomic<bool> settled_{false};
  static constexpr std::chrono::milliseconds kSettleTime{50};
  std::mutex match_mutex_;
  std::condition_variable match_cv_;
};

template <class S>
class Client : public ClientBase {
 public:
  using Request = typename S::Request;
  using Response = typename S::Response;
  using SharedPtr = std::shared_ptr<Client<S>>;
  using SharedResponse = std::shared_ptr<Response>;
  using SharedFuture = std::shared_future<SharedResponse>;
  using ResponseCallback = std::function<void(SharedFuture)>;

  Client(std::shared_ptr<detail::NodeBase> node, const std::string& name, const QoS& qos,
         std::shared_ptr<CallbackGroup> group)
      : ClientBase(std::move(node), name, mantis_interfaces::ServiceSupport<S>::info(), qos,
                   std::move(group)) {}

  /// Sends the request; the future completes when the reply is processed by
  /// the executor spinning this client's node. Throws std::runtime_error when
  /// the request cannot be serialised or written.
  SharedFuture async_send_request(const std::shared_ptr<Request>& request,
                                  ResponseCallback callback = nullptr) {
    return async_send_request(*request, std::move(callback));
  }
  SharedFuture async_send_request(const Request& request, ResponseCallback callback = nullptr) {
    std::vector<std::uint8_t> bytes;
    if (auto st = mantis_interfaces::serialize(request, bytes, detail::kRequestHeaderSize);
        !st.ok()) {
      throw std::runtime_error("client " + name_ + ": cannot serialise the request: " +
                               st.message());
    }
    std::lock_guard lock(pending_mutex_);  // a fast reply must find its entry
    const std::int64_t seq = send(bytes);
    Pending& p = pending_[seq];
    p.callback = std::move(callback);
    p.future = p.promise.get_future().share();
    return p.future;
  }

  /// Forgets a request (its future never completes).
  bool remove_pending_request(std::int64_t sequence) {
    std::lock_guard lock(pending_mutex_);
    return pending_.erase(sequence) > 0;
  }
  std::size_t pending_requests() const {
    std::lock_guard lock(pending_mutex_);
    return pending_.size();
  }

 protected:
  void handle_reply(std::int64_t sequence, const std::uint8_t* data, std::size_t size) override {
    Pending p;
    {
      std::lock_guard lock(pending_mutex_);
      auto it = pending_.find(sequence);
      if (it == pending_.end()) return;  // removed, or a duplicate
      p = std::move(it->second);
      pending_.erase(it);
    }
    auto res = std::make_shared<Response>();
    if (auto st = mantis_interfaces::deserialize(data, size, *res, detail::kRequestHeaderSize);
        !st.ok()) {
      p.promise.set_exception(std::make_exception_ptr(
          std::runtime_error("client " + name_ + ": bad reply: " + st.message())));
    } else {
      p.promise.set_value(std::move(res));
    }
    if (p.callback) p.callback(p.future);
  }

 private:
  struct Pending {
    std::promise<SharedResponse> promise;
    SharedFuture future;
    ResponseCallback callback;
  };
  mutable std::mutex pending_mutex_;
  std::map<std::int64_t, Pending> pending_;
};

}  // namespace mantis
