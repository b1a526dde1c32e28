#include "calibration/pool/wire.hpp"

#include "calibration/lab/spec.hpp"

#include <cstring>
#include <stdexcept>
#include <type_traits>

namespace calidem::pool {

namespace {

// First byte of every message: what it is, and the encoding's version.
constexpr unsigned char request_tag = 0x51, reply_tag = 0x52;

class Writer {
public:
  explicit Writer(unsigned char tag) { out_.push_back(tag); }
  template <class T> void put(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto at = out_.size();
    out_.resize(at + sizeof v);
    std::memcpy(out_.data() + at, &v, sizeof v);
  }
  void put(const std::vector<double>& v) {
    put<std::uint64_t>(v.size());
    for (const double x : v) put(x);
  }
  void put(const std::string& s) {
    put<std::uint64_t>(s.size());
    out_.insert(out_.end(), s.begin(), s.end());
  }
  void put(const lab::ContactSpec& c) {
    // Every field of the descriptor, in its order: a field added there travels too.
    for (const auto& f : lab::ContactSpec::fields()) put(c.*(f.member));
  }
  Bytes take() { return std::move(out_); }

private:
  Bytes out_;
};

class Reader {
public:
  Reader(const Bytes& b, unsigned char tag, const char* what) : b_(b), what_(what) {
    if (b_.empty() || b_[0] != tag) fail("wrong message type");
    at_ = 1;
  }
  template <class T> T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    if (b_.size() - at_ < sizeof(T)) fail("truncated");
    T v;
    std::memcpy(&v, b_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::vector<double> doubles() {
    const auto n = get<std::uint64_t>();
    if (n > (b_.size() - at_) / sizeof(double)) fail("truncated vector");
    std::vector<double> v(n);
    for (auto& x : v) x = get<double>();
    return v;
  }
  std::string text() {
    const auto n = get<std::uint64_t>();
    if (n > b_.size() - at_) fail("truncated string");
    std::string s(reinterpret_cast<const char*>(b_.data() + at_), n);
    at_ += n;
    return s;
  }
  lab::ContactSpec contact() {
    lab::ContactSpec c;
    for (const auto& f : lab::ContactSpec::fields()) c.*(f.member) = get<double>();
    return c;
  }
  void done() const {
    if (at_ != b_.size()) fail("trailing bytes");
  }

private:
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error(std::string("evaluation pool: malformed ") + what_ + " message (" + why + ")");
  }
  const Bytes& b_;
  const char* what_;
  std::size_t at_ = 0;
};

Bytes encode_request(const Request& r, bool with_label) {
  Writer w(request_tag);
  w.put(r.seed);
  w.put(r.input.contact);
  w.put(r.input.sigma_1);
  w.put(r.input.k0_stress);
  w.put(with_label ? r.input.label : std::string());
  return w.take();
}

} // namespace

Bytes encode(const Request& r) {
  return encode_request(r, true);
}

Bytes request_key(const Request& r) {
  return encode_request(r, false);
}

Request decode_request(const Bytes& b) {
  Reader in(b, request_tag, "request");
  Request r;
  r.seed = in.get<std::uint64_t>();
  r.input.contact = in.contact();
  r.input.sigma_1 = in.doubles();
  r.input.k0_stress = in.get<double>();
  r.input.label = in.text();
  in.done();
  return r;
}

Bytes encode(const Reply& r) {
  Writer w(reply_tag);
  w.put(static_cast<std::uint8_t>(r.status));
  w.put(r.message);
  w.put(r.outputs.sigma_u);
  w.put(r.outputs.bulk_density);
  w.put<std::uint8_t>(r.outputs.k0.has_value());
  w.put(r.outputs.k0.value_or(0.0));
  return w.take();
}

Reply decode_reply(const Bytes& b) {
  Reader in(b, reply_tag, "reply");
  Reply r;
  const auto status = in.get<std::uint8_t>();
  if (status > static_cast<std::uint8_t>(Reply::Status::fatal))
    throw std::runtime_error("evaluation pool: malformed reply message (status " + std::to_string(status) +
                             ")");
  r.status = static_cast<Reply::Status>(status);
  r.message = in.text();
  r.outputs.sigma_u = in.doubles();
  r.outputs.bulk_density = in.doubles();
  const bool has_k0 = in.get<std::uint8_t>() != 0;
  const double k0 = in.get<double>();
  if (has_k0) r.outputs.k0 = k0;
  in.done();
  return r;
}

} // namespace calidem::pool
