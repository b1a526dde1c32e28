// The pool's messages (calibration/pool/wire.hpp): what a worker decodes is what rank 0 encoded,
// bit for bit (NaN outputs of a failed level, no K0, every contact field), and a malformed message
// is an error, never a wrong evaluation.
#include "calibration/pool/wire.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>

using namespace calidem;

namespace {
bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
} // namespace

TEST_CASE("pool wire: a request travels bit for bit, every contact field with it") {
  pool::Request r;
  double v = 0.1;
  for (const auto& f : lab::ContactSpec::fields()) r.input.contact.*(f.member) = (v *= 1.7); // none default
  r.input.sigma_1 = {20e3, 40e3 + 1e-9, 1.0 / 3.0};
  r.input.k0_stress = 51234.5;
  r.input.label = "kprs_e12_mc_1";
  r.seed = 0xfedcba9876543210ULL;
  const pool::Request d = pool::decode_request(pool::encode(r));
  for (const auto& f : lab::ContactSpec::fields())
    CHECK(same_bits(d.input.contact.*(f.member), r.input.contact.*(f.member)));
  REQUIRE(d.input.sigma_1.size() == 3);
  for (int i = 0; i < 3; ++i) CHECK(same_bits(d.input.sigma_1[i], r.input.sigma_1[i]));
  CHECK(same_bits(d.input.k0_stress, r.input.k0_stress));
  CHECK(d.input.label == r.input.label);
  CHECK(d.seed == r.seed);
  CHECK(d.input.core == nullptr);
}

TEST_CASE("pool wire: the dedupe key ignores the label and nothing else") {
  pool::Request a;
  a.input.sigma_1 = {20e3};
  pool::Request b = a;
  b.input.label = "another label";
  CHECK(pool::request_key(a) == pool::request_key(b));
  CHECK(pool::encode(a) != pool::encode(b));
  pool::Request c = a;
  c.seed = 2;
  CHECK(pool::request_key(a) != pool::request_key(c));
  pool::Request e = a;
  e.input.contact.wall_friction = 0.1; // a field no calibration sets still counts
  CHECK(pool::request_key(a) != pool::request_key(e));
  pool::Request g = a;
  g.input.k0_stress += 1;
  CHECK(pool::request_key(a) != pool::request_key(g));
}

TEST_CASE("pool wire: replies keep their status, message, NaNs and the absence of K0") {
  pool::Reply r;
  r.status = pool::Reply::Status::evaluation_failed;
  r.message = "level 2 of 3: the sample collapsed";
  r.outputs.sigma_u = {1234.5, std::nan("")};
  r.outputs.bulk_density = {1500.25, std::numeric_limits<double>::quiet_NaN()};
  const pool::Reply d = pool::decode_reply(pool::encode(r));
  CHECK(d.status == r.status);
  CHECK(d.message == r.message);
  REQUIRE(d.outputs.sigma_u.size() == 2);
  CHECK(d.outputs.sigma_u[0] == 1234.5);
  CHECK(std::isnan(d.outputs.sigma_u[1]));
  CHECK(d.outputs.bulk_density[0] == 1500.25);
  CHECK(!d.outputs.k0.has_value());
  r.status = pool::Reply::Status::ok;
  r.outputs.k0 = 0.0; // a K0 of zero is a value, not "none"
  const pool::Reply k = pool::decode_reply(pool::encode(r));
  REQUIRE(k.outputs.k0.has_value());
  CHECK(*k.outputs.k0 == 0.0);
}

TEST_CASE("pool wire: malformed messages are errors") {
  pool::Request r;
  r.input.sigma_1 = {20e3, 40e3};
  const pool::Bytes good = pool::encode(r);
  for (std::size_t n = 0; n < good.size(); ++n) {
    const pool::Bytes cut(good.begin(), good.begin() + static_cast<long>(n));
    CHECK_THROWS_AS(pool::decode_request(cut), std::runtime_error);
  }
  pool::Bytes longer = good;
  longer.push_back(0);
  CHECK_THROWS_AS(pool::decode_request(longer), std::runtime_error);
  CHECK_THROWS_AS(pool::decode_reply(good), std::runtime_error); // a request is not a reply
  pool::Bytes bad_status = pool::encode(pool::Reply{});
  bad_status[1] = 9;
  CHECK_THROWS_AS(pool::decode_reply(bad_status), std::runtime_error);
}
