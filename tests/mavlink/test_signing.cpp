// MAVLink 2 signing: known answers (computed with Python's hashlib, independently of OpenSSL and
// of this code), every verifier verdict and its boundaries, the per-link timestamp and no
// allocation per frame. Key files: test_signing_key.cpp; node-mavlink: test_signing_node_peer.cpp.

#include <gtest/gtest.h>
#include <openssl/crypto.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <set>
#include <string>
#include <vector>

#include "signing_fixtures.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/datagram_parser.hpp"
#include "topex/mavlink/enums.hpp"
#include "topex/mavlink/messages.hpp"
#include "topex/mavlink/signing.hpp"

// Every allocation of this test binary, C++ and OpenSSL's, is counted, so that the per-frame
// paths can be shown to allocate nothing.
namespace {
std::atomic<long> g_allocations{0};

void* countedMalloc(std::size_t n, const char*, int) {
  ++g_allocations;
  return std::malloc(n);
}
void* countedRealloc(void* p, std::size_t n, const char*, int) {
  ++g_allocations;
  return std::realloc(p, n);
}
void countedFree(void* p, const char*, int) { std::free(p); }

// Must run before OpenSSL allocates anything, which is why it is a static initialiser.
const bool g_crypto_counted = CRYPTO_set_mem_functions(countedMalloc, countedRealloc, countedFree);
}  // namespace

// Out of line, so the compiler does not pair an inlined free() with the caller's new expression.
[[gnu::noinline]] void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace topex::mavlink {
namespace {

using namespace signing_test;

// ---------------------------------------------------------------------------------------------
// Known answers and the frame-level functions

TEST(SigningKat, Sha256PrefixOfTheZeroKeyAlone) {
  // SHA-256 of 32 zero bytes is 66687aadf862bd77...
  const auto sig = computeSignature(SigningKey{}, {});
  EXPECT_EQ(toHex(sig), "66687aadf862");
}

TEST(SigningKat, HeartbeatVectorSigned) {
  FrameBuffer buf = bufferOf(kHeartbeatHex);
  const std::size_t n =
      signFrame(buf, 21, Heartbeat::kCrcExtra, kKey, 3, kKatTimestamp);
  ASSERT_EQ(n, 21 + kSignatureLen);
  EXPECT_EQ(toHex(bytesOf(buf, n)), kHeartbeatSignedHex);
  EXPECT_TRUE(signatureMatches(kKey, bytesOf(buf, n)));
  EXPECT_FALSE(signatureMatches(kOtherKey, bytesOf(buf, n)));
}

TEST(SigningKat, SignedVectorDecodesWithItsSignatureBlock) {
  const auto bytes = fromHex(kHeartbeatSignedHex);
  DatagramParser parser;
  const auto parsed = parser.parse(bytes);
  ASSERT_EQ(parsed.frames.size(), 1u);
  const Frame& f = parsed.frames.front();
  ASSERT_TRUE(f.signature);
  EXPECT_EQ(f.signature->link_id, 3);
  EXPECT_EQ(f.signature->timestamp, kKatTimestamp);
  EXPECT_EQ(toHex(f.signature->signature), "507f05cd20f3");
  SignatureVerifier verifier(kKey);
  EXPECT_EQ(verifier.verify(f, 0), SignatureCheck::kAccepted);
}

TEST(SignFrame, RefusesWhatIsNotOneUnsignedV2FrameAndLeavesItAlone) {
  const FrameBuffer good = bufferOf(kHeartbeatHex);
  auto refused = [&](FrameBuffer buf, std::size_t len, std::uint64_t ts = 1) {
    const FrameBuffer before = buf;
    const std::size_t n = signFrame(buf, len, Heartbeat::kCrcExtra, kKey, 0, ts);
    return n == 0 && buf == before;
  };
  EXPECT_TRUE(refused(good, 20));  // length disagrees with the len byte
  EXPECT_TRUE(refused(good, 22));
  EXPECT_TRUE(refused(good, 0));
  EXPECT_TRUE(refused(good, kMaxFrameLen));
  EXPECT_TRUE(refused(good, 21, kMaxSigningTimestamp + 1));
  FrameBuffer v1 = good;
  v1[0] = kMagicV1;
  EXPECT_TRUE(refused(v1, 21));
  FrameBuffer bad_crc = good;
  bad_crc[20] ^= 1;
  EXPECT_TRUE(refused(bad_crc, 21));
  FrameBuffer flagged = good;
  flagged[2] = 0x02;
  EXPECT_TRUE(refused(flagged, 21));
  FrameBuffer already = bufferOf(kHeartbeatSignedHex);
  EXPECT_TRUE(refused(already, 34));
  FrameBuffer ok = good;
  EXPECT_EQ(signFrame(ok, 21, Heartbeat::kCrcExtra, kKey, 0, kMaxSigningTimestamp), 34u);
}

TEST(SignFrame, LongestPayloadFitsTheBuffer) {
  Odometry od;
  od.quality = -1;  // keeps all 233 bytes
  FrameBuffer buf{};
  const std::size_t n = encodeMessage(od, FrameSource{1, 1, 0}, buf);
  ASSERT_EQ(n, 12u + 233u);
  const std::size_t s = signFrame(buf, n, Odometry::kCrcExtra, kKey, 9, 1234);
  ASSERT_EQ(s, n + kSignatureLen);
  EXPECT_TRUE(signatureMatches(kKey, bytesOf(buf, s)));
  SignatureVerifier v(kKey);
  EXPECT_EQ(v.verify(decodeOne(bytesOf(buf, s)), 0), SignatureCheck::kAccepted);
}

TEST(SignatureMatches, FalseForMalformedInput) {
  auto signed_bytes = fromHex(kHeartbeatSignedHex);
  EXPECT_FALSE(signatureMatches(kKey, fromHex(kHeartbeatHex)));
  EXPECT_FALSE(signatureMatches(kKey, std::span(signed_bytes).first(signed_bytes.size() - 1)));
  EXPECT_FALSE(signatureMatches(kKey, {}));
  auto tampered = signed_bytes;
  tampered[12] ^= 0x80;  // payload
  EXPECT_FALSE(signatureMatches(kKey, tampered));
  auto ts = signed_bytes;
  ts[22 + 1] ^= 1;  // timestamp
  EXPECT_FALSE(signatureMatches(kKey, ts));
}

TEST(SigningTimestamp, FromUnixMicroseconds) {
  constexpr std::int64_t epoch_us = kSigningEpochUnixSeconds * 1000000;
  static_assert(signingTimestampFromUnixMicros(epoch_us) == 0);
  static_assert(signingTimestampFromUnixMicros(epoch_us + 1000000) == kSigningTicksPerSecond);
  static_assert(signingTimestampFromUnixMicros(epoch_us + 19) == 1);
  static_assert(signingTimestampFromUnixMicros(0) == 0);
  static_assert(signingTimestampFromUnixMicros(-5) == 0);
  static_assert(signingTimestampFromUnixMicros(std::numeric_limits<std::int64_t>::max()) ==
                kMaxSigningTimestamp);
  // 2025-01-01 00:00:00 UTC is 1735689600 Unix seconds: ten years of ticks.
  EXPECT_EQ(signingTimestampFromUnixMicros(std::int64_t{1735689600} * 1000000),
            std::uint64_t{1735689600 - 1420070400} * kSigningTicksPerSecond);
}

// ---------------------------------------------------------------------------------------------
// The signing side: timestamps per link

TEST(LinkSigner, TimestampsNeverGoBackwardsAndStepAtLeastOne) {
  LinkSigner signer(kKey, 5);
  std::vector<std::uint64_t> stamps;
  for (std::uint64_t now : {1000u, 1000u, 1000u, 900u, 0u, 5000u, 4999u}) {
    FrameBuffer buf{};
    const std::size_t n = encodeMessage(heartbeat(), FrameSource{1, 191, 0}, buf);
    ASSERT_EQ(signer.sign(buf, n, Heartbeat::kCrcExtra, now), n + kSignatureLen);
    const Frame f = decodeOne(bytesOf(buf, n + kSignatureLen));
    EXPECT_EQ(f.signature->link_id, 5);
    stamps.push_back(f.signature->timestamp);
    EXPECT_EQ(signer.lastTimestamp(), f.signature->timestamp);
  }
  EXPECT_EQ(stamps, (std::vector<std::uint64_t>{1000, 1001, 1002, 1003, 1004, 5000, 5001}));
}

TEST(LinkSigner, StartsAfterTheStoredTimestampAndFollowsAdvanceTo) {
  LinkSigner signer(kKey, 0, 777);
  FrameBuffer buf{};
  std::size_t n = encodeMessage(heartbeat(), FrameSource{1, 1, 0}, buf);
  ASSERT_GT(signer.sign(buf, n, Heartbeat::kCrcExtra, 10), 0u);
  EXPECT_EQ(signer.lastTimestamp(), 778u);
  signer.advanceTo(100);  // older: no effect
  EXPECT_EQ(signer.lastTimestamp(), 778u);
  signer.advanceTo(2000);
  n = encodeMessage(heartbeat(), FrameSource{1, 1, 1}, buf);
  ASSERT_GT(signer.sign(buf, n, Heartbeat::kCrcExtra, 10), 0u);
  EXPECT_EQ(signer.lastTimestamp(), 2001u);
}

TEST(LinkSigner, StopsAtTheEndOfThe48BitRange) {
  LinkSigner signer(kKey, 0, kMaxSigningTimestamp - 1);
  FrameBuffer buf{};
  const std::size_t n = encodeMessage(heartbeat(), FrameSource{1, 1, 0}, buf);
  FrameBuffer copy = buf;
  ASSERT_EQ(signer.sign(copy, n, Heartbeat::kCrcExtra, 0), n + kSignatureLen);
  EXPECT_EQ(signer.lastTimestamp(), kMaxSigningTimestamp);
  copy = buf;
  EXPECT_EQ(signer.sign(copy, n, Heartbeat::kCrcExtra, 0), 0u);
  EXPECT_EQ(copy, buf);
  LinkSigner future(kKey, 0);
  EXPECT_EQ(future.sign(copy, n, Heartbeat::kCrcExtra, kMaxSigningTimestamp + 1), 0u);
  EXPECT_EQ(future.lastTimestamp(), 0u);  // a failed sign does not spend a timestamp
}

TEST(SigningSender, FramesDecodeVerifyAndCountSequence) {
  SigningSender sender(1, kMavCompIdOnboardComputer, kKey, 2, 0);
  SignatureVerifier verifier(kKey);
  DatagramParser parser;
  for (std::uint64_t i = 0; i < 300; ++i) {
    FrameBuffer buf{};
    const std::size_t n = sender.encode(heartbeat(static_cast<std::uint32_t>(i)), buf, 50000 + i / 3);
    ASSERT_GT(n, 0u);
    int frames = 0;
    parser.parse(
        std::span(buf).first(n),
        [&](const Frame& f) {
          ++frames;
          EXPECT_EQ(f.header.seq, static_cast<std::uint8_t>(i));
          EXPECT_EQ(decodeMessage<Heartbeat>(f)->custom_mode, i);
          EXPECT_EQ(verifier.verify(f, 50000), SignatureCheck::kAccepted) << i;
        },
        [](const Rejection& r) { ADD_FAILURE() << toString(r.reason); });
    EXPECT_EQ(frames, 1);
  }
  EXPECT_EQ(verifier.counters().count(SignatureCheck::kAccepted), 300u);
  EXPECT_EQ(parser.counters().signed_frames, 300u);
  EXPECT_EQ(sender.sender().nextSeq(), 300 % 256);
}

// ---------------------------------------------------------------------------------------------
// The verifier: every verdict

TEST(SignatureVerifier, WithoutAKeyAcceptsEverything) {
  SignatureVerifier off;
  EXPECT_FALSE(off.enabled());
  const Frame unsigned_frame = decodeOne(fromHex(kHeartbeatHex));
  Frame forged = signedFrame(kOtherKey, 1, 1, 0, 10);
  EXPECT_EQ(off.verify(unsigned_frame, 0), SignatureCheck::kAccepted);
  EXPECT_EQ(off.verify(forged, 0), SignatureCheck::kAccepted);
  EXPECT_EQ(off.verify(forged, 0), SignatureCheck::kAccepted);
  EXPECT_EQ(off.counters().count(SignatureCheck::kAccepted), 3u);
  EXPECT_EQ(off.streamCount(), 0u);
}

TEST(SignatureVerifier, RejectsUnsigned) {
  SignatureVerifier v(kKey);
  EXPECT_TRUE(v.enabled());
  EXPECT_EQ(v.verify(decodeOne(fromHex(kHeartbeatHex)), 0), SignatureCheck::kUnsigned);
  EXPECT_EQ(v.counters().count(SignatureCheck::kUnsigned), 1u);
}

TEST(SignatureVerifier, RejectsWrongSignaturesWithoutTouchingState) {
  SignatureVerifier v(kKey);
  // Another key, far in the future: must not move the local timestamp or open a stream.
  EXPECT_EQ(v.verify(signedFrame(kOtherKey, 1, 1, 0, 900000000), 0),
            SignatureCheck::kBadSignature);
  EXPECT_EQ(v.localTimestamp(), 0u);
  EXPECT_EQ(v.streamCount(), 0u);

  Frame f = signedFrame(kKey, 1, 1, 0, 1000);
  Frame bad_sig = f;
  bad_sig.signature->signature[5] ^= 1;
  EXPECT_EQ(v.verify(bad_sig, 0), SignatureCheck::kBadSignature);
  Frame bad_ts = f;
  bad_ts.signature->timestamp += 1;
  EXPECT_EQ(v.verify(bad_ts, 0), SignatureCheck::kBadSignature);
  Frame bad_link = f;
  bad_link.signature->link_id = 1;
  EXPECT_EQ(v.verify(bad_link, 0), SignatureCheck::kBadSignature);
  Frame bad_payload = f;
  bad_payload.payload[0] ^= 1;  // as if an attacker fixed the CRC after editing it
  EXPECT_EQ(v.verify(bad_payload, 0), SignatureCheck::kBadSignature);
  Frame bad_seq = f;
  bad_seq.header.seq = 9;
  EXPECT_EQ(v.verify(bad_seq, 0), SignatureCheck::kBadSignature);
  Frame unknown = f;
  unknown.header.msgid = 99999;
  EXPECT_EQ(v.verify(unknown, 0), SignatureCheck::kBadSignature);
  EXPECT_EQ(v.counters().count(SignatureCheck::kBadSignature), 7u);
  EXPECT_EQ(v.streamCount(), 0u);

  EXPECT_EQ(v.verify(f, 0), SignatureCheck::kAccepted);
}

TEST(SignatureVerifier, RejectsReplaysPerStream) {
  SignatureVerifier v(kKey);
  const Frame a = signedFrame(kKey, 1, 1, 0, 5000);
  EXPECT_EQ(v.verify(a, 0), SignatureCheck::kAccepted);
  EXPECT_EQ(v.verify(a, 0), SignatureCheck::kReplay);  // the same frame again
  EXPECT_EQ(v.verify(signedFrame(kKey, 1, 1, 0, 4999), 0), SignatureCheck::kReplay);
  EXPECT_EQ(v.verify(signedFrame(kKey, 1, 1, 0, 5000, 99), 0), SignatureCheck::kReplay);
  EXPECT_EQ(v.verify(signedFrame(kKey, 1, 1, 0, 5001), 0), SignatureCheck::kAccepted);
  // The same timestamp on another link, component or system is another stream.
  EXPECT_EQ(v.verify(signedFrame(kKey, 1, 1, 1, 5000), 0), SignatureCheck::kAccepted);
  EXPECT_EQ(v.verify(signedFrame(kKey, 1, 2, 0, 5000), 0), SignatureCheck::kAccepted);
  EXPECT_EQ(v.verify(signedFrame(kKey, 2, 1, 0, 5000), 0), SignatureCheck::kAccepted);
  EXPECT_EQ(v.verify(signedFrame(kKey, 2, 1, 0, 5000), 0), SignatureCheck::kReplay);
  EXPECT_EQ(v.streamCount(), 4u);
  EXPECT_EQ(v.counters().count(SignatureCheck::kReplay), 4u);
  EXPECT_EQ(v.localTimestamp(), 5001u);
}

TEST(SignatureVerifier, RejectsFramesMoreThanAMinuteBehindTheLocalTimestamp) {
  constexpr std::uint64_t now = 100 * kSigningOneMinute;
  SignatureVerifier v(kKey);
  // A new stream exactly one minute behind is in; one tick more is out.
  EXPECT_EQ(v.verify(signedFrame(kKey, 1, 1, 0, now - kSigningOneMinute - 1), now),
            SignatureCheck::kTooOld);
  EXPECT_EQ(v.verify(signedFrame(kKey, 1, 1, 0, now - kSigningOneMinute), now),
            SignatureCheck::kAccepted);
  // Accepted frames move the local timestamp forward, even without a clock (now = 0)...
  SignatureVerifier no_clock(kKey);
  EXPECT_EQ(no_clock.verify(signedFrame(kKey, 1, 1, 0, now), 0), SignatureCheck::kAccepted);
  EXPECT_EQ(no_clock.localTimestamp(), now);
  // ...so a stream lagging the newest accepted one by more than a minute is stale.
  EXPECT_EQ(no_clock.verify(signedFrame(kKey, 2, 1, 0, now - kSigningOneMinute - 1), 0),
            SignatureCheck::kTooOld);
  EXPECT_EQ(no_clock.verify(signedFrame(kKey, 2, 1, 0, now - kSigningOneMinute), 0),
            SignatureCheck::kAccepted);
  // The rule holds for a known stream too (mavlink.io, "Accepting Signed Packets").
  EXPECT_EQ(no_clock.verify(signedFrame(kKey, 2, 1, 0, now - kSigningOneMinute + 1), 3 * now),
            SignatureCheck::kTooOld);
  EXPECT_EQ(no_clock.localTimestamp(), 3 * now);
  EXPECT_EQ(no_clock.counters().count(SignatureCheck::kTooOld), 2u);
}

TEST(SignatureVerifier, RejectsFramesTooFarAheadOfTheClock) {
  constexpr std::uint64_t now = 100 * kSigningOneMinute;
  SignatureVerifier v(kKey);
  EXPECT_EQ(v.verify(signedFrame(kKey, 1, 1, 0, now + kSigningOneMinute + 1), now),
            SignatureCheck::kTooFarAhead);
  EXPECT_EQ(v.localTimestamp(), now);  // not moved by the rejected frame
  EXPECT_EQ(v.verify(signedFrame(kKey, 1, 1, 0, now + kSigningOneMinute), now),
            SignatureCheck::kAccepted);
  EXPECT_EQ(v.localTimestamp(), now + kSigningOneMinute);
  // Without a clock there is nothing to measure the lead against.
  SignatureVerifier no_clock(kKey);
  EXPECT_EQ(no_clock.verify(signedFrame(kKey, 1, 1, 0, kMaxSigningTimestamp - 5), 0),
            SignatureCheck::kAccepted);
  // max_lead = 0 turns the bound off; a tighter max_age is honoured.
  SignatureVerifier unbounded(kKey, VerifierOptions{.max_age = 10, .max_lead = 0});
  EXPECT_EQ(unbounded.verify(signedFrame(kKey, 1, 1, 0, now * 2), now), SignatureCheck::kAccepted);
  EXPECT_EQ(unbounded.verify(signedFrame(kKey, 2, 1, 0, now * 2 - 11), now),
            SignatureCheck::kTooOld);
  EXPECT_EQ(unbounded.verify(signedFrame(kKey, 2, 1, 0, now * 2 - 10), now),
            SignatureCheck::kAccepted);
}

TEST(SignatureVerifier, BoundedStreamTableKeepsEveryStreamItHas) {
  SignatureVerifier v(kKey);
  for (std::size_t i = 0; i < SignatureVerifier::kMaxStreams; ++i) {
    EXPECT_EQ(v.verify(signedFrame(kKey, static_cast<std::uint8_t>(i), 1, 0, 100 + i), 0),
              SignatureCheck::kAccepted);
  }
  EXPECT_EQ(v.streamCount(), SignatureVerifier::kMaxStreams);
  EXPECT_EQ(v.verify(signedFrame(kKey, 200, 1, 0, 1000), 0), SignatureCheck::kTooManyStreams);
  EXPECT_EQ(v.verify(signedFrame(kKey, 1, 1, 7, 1000), 0), SignatureCheck::kTooManyStreams);
  // Known streams go on; their replays are still caught.
  EXPECT_EQ(v.verify(signedFrame(kKey, 0, 1, 0, 1001), 0), SignatureCheck::kAccepted);
  EXPECT_EQ(v.verify(signedFrame(kKey, 3, 1, 0, 103), 0), SignatureCheck::kReplay);
  EXPECT_EQ(v.streamCount(), SignatureVerifier::kMaxStreams);
  EXPECT_EQ(v.counters().count(SignatureCheck::kTooManyStreams), 2u);
  EXPECT_EQ(v.counters().rejectedTotal(), 3u);
}

TEST(SignatureVerifier, ReasonNamesAreDistinct) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < kSignatureCheckCount; ++i) {
    names.insert(toString(static_cast<SignatureCheck>(i)));
  }
  EXPECT_EQ(names.size(), kSignatureCheckCount);
  EXPECT_EQ(names.count("unknown_check"), 0u);
  EXPECT_STREQ(toString(SignatureCheck::kReplay), "replay");
}

TEST(SignatureVerifier, NoAllocationPerFrame) {
  SignatureVerifier v(kKey);
  SigningSender sender(1, 1, kKey, 0);
  std::vector<FrameBuffer> frames(64);
  std::vector<std::size_t> sizes(64);
  Frame decoded;
  // Warm-up outside the count (first-use initialisation, if any, is start-up cost).
  sizes[0] = sender.encode(heartbeat(), frames[0], 10);
  ASSERT_FALSE(decodeFrame(std::span(frames[0]).first(sizes[0]), decoded, &findKnownMessage).reject);
  ASSERT_EQ(v.verify(decoded, 10), SignatureCheck::kAccepted);

  const long before = g_allocations.load();
  for (std::size_t i = 1; i < frames.size(); ++i) {
    sizes[i] = sender.encode(heartbeat(static_cast<std::uint32_t>(i)), frames[i], 10 + i);
    decodeFrame(std::span(frames[i]).first(sizes[i]), decoded, &findKnownMessage);
    v.verify(decoded, 10 + i);
    v.verify(decoded, 10 + i);  // a replay
  }
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0);
  EXPECT_EQ(v.counters().count(SignatureCheck::kAccepted), 64u);
  EXPECT_EQ(v.counters().count(SignatureCheck::kReplay), 63u);
  if (!g_crypto_counted) {
    GTEST_SKIP() << "OpenSSL allocated before its allocator could be counted; C++ only";
  }
}

}  // namespace
}  // namespace topex::mavlink
