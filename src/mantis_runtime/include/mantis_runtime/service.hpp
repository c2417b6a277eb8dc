// Services: requests on DDS topic rq/<service>Request, replies on
// rr/<service>Reply, each sample carrying rmw_cyclonedds' 16-byte header
// {uint64 client_guid; int64 sequence_number} right after the CDR header.
//
//   auto srv = node.create_service<std_srvs::srv::SetBool>("enable",
//       [](const std::shared_ptr<std_srvs::srv::SetBool::Request>& req,
//          std::shared_ptr<std_srvs::srv::SetBool::Response>& res) { res->success = req->data; });
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include "mantis_interfaces/serialization.hpp"
#include "mantis_rmw/middleware.hpp"
#include "mantis_runtime/detail/core.hpp"
#include "mantis_runtime/qos.hpp"

namespace mantis {

namespace detail {
inline constexpr std::size_t kRequestHeaderSize = 16;
struct RequestHeader {
  std::uint64_t client_guid = 0;
  std::int64_t sequence_number = 0;
};
/// Writes the header into bytes[4..20) (bytes from serialize(msg, bytes, 16)).
void write_request_header(std::vector<std::uint8_t>& bytes, const RequestHeader& h);
/// Reads it; false when the sample is too short.
bool read_request_header(const std::uint8_t* data, std::size_t size, RequestHeader& h);
}  // namespace detail

class ServiceBase : public detail::Executable {
 public:
  ServiceBase(std::shared_ptr<detail::NodeBase> node, const std::string& service_name,
              const mantis_interfaces::ServiceInfo& info, const QoS& qos,
              std::shared_ptr<CallbackGroup> group);
  ~ServiceBase() override;

  /// Fully qualified service name.
  const std::string& get_service_name() const { return name_; }
  std::uint64_t requests_handled() const { return handled_.load(); }
  /// Requests that could not be decoded (dropped, logged).
  std::uint64_t bad_requests() const { return bad_.load(); }

  bool try_claim() override;
  void execute() override;

 protected:
  /// Decodes, runs the callback, encodes into `reply` (with prefix 16).
  /// Returns an error text when the request cannot be decoded.
  virtual std::string handle(const std::uint8_t* data, std::size_t size,
                             std::vector<std::uint8_t>& reply) = 0;

  std::string name_;
  const mantis_interfaces::ServiceInfo* info_;
  std::unique_ptr<rmw::Reader> request_reader_;
  std::unique_ptr<rmw::Writer> reply_writer_;
  std::atomic<bool> ready_{true};
  std::atomic<std::uint64_t> handled_{0};
  std::atomic<std::uint64_t> bad_{0};
};

template <class S>
class Service : public ServiceBase {
 public:
  using Request = typename S::Request;
  using Response = typename S::Response;
  using SharedPtr = std::shared_ptr<Service<S>>;
  using Callback = std::function<void(const std::shared_ptr<Request>&, std::shared_ptr<Response>&)>;

  Service(std::shared_ptr<detail::NodeBase> node, const std::string& name, Callback cb,
          const QoS& qos, std::shared_ptr<CallbackGroup> group)
      : ServiceBase(std::move(node), name, mantis_interfaces::ServiceSupport<S>::info(), qos,
                    std::move(group)),
        callback_(std::move(cb)) {}

  template <class F>
  static Callback wrap(F&& f) {
    using D = std::decay_t<F>;
    if constexpr (std::is_invocable_v<D&, std::shared_ptr<Request>&, std::shared_ptr<Response>&>) {
      return Callback(std::forward<F>(f));
    } else {
      static_assert(std::is_invocable_v<D&, const Request&, Response&>,
                    "service callback must take (const std::shared_ptr<const Request>&, "
                    "std::shared_ptr<Response>&) or (const Request&, Response&)");
      return [g = D(std::forward<F>(f))](const std::shared_ptr<Request>& req,
                                         std::shared_ptr<Response>& res) mutable { g(*req, *res); };
    }
  }

 protected:
  std::string handle(const std::uint8_t* data, std::size_t size,
                     std::vector<std::uint8_t>& reply) override {
    auto req = std::make_shared<Request>();
    if (auto st = mantis_interfaces::deserialize(data, size, *req, detail::kRequestHeaderSize);
        !st.ok()) {
      return st.message();
    }
    auto res = std::make_shared<Response>();
    callback_(req, res);
    if (auto st = mantis_interfaces::serialize(*res, reply, detail::kRequestHeaderSize); !st.ok()) {
      return "cannot serialise the response: " + st.message();
    }
    return {};
  }

 private:
  Callback callback_;
};

}  // namespace mantis
