// MAVLink 2 signing keys: the key text and the key file's checks (owner-only mode, regular file,
// bounded size), each error naming the file.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "signing_fixtures.hpp"

namespace topex::mavlink {
namespace {

namespace fs = std::filesystem;
using namespace signing_test;

// ---------------------------------------------------------------------------------------------
// Key text and key files

TEST(SigningKey, ParsesHexWithSurroundingWhitespace) {
  EXPECT_EQ(keyFromHex(kKeyHex).bytes, kKey.bytes);
  std::string upper = kKeyHex;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  EXPECT_EQ(parseSigningKeyHex("  " + upper + "\r\n", "x").bytes, kKey.bytes);
  EXPECT_EQ(kKey.bytes[31], 0x1f);
}

TEST(SigningKey, RejectsOtherText) {
  auto message = [](const std::string& text) -> std::string {
    try {
      parseSigningKeyHex(text, "k.key");
    } catch (const SigningKeyError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message(kKeyHex.substr(2)).find("k.key: a signing key is 64 hex digits"),
            std::string::npos);
  EXPECT_NE(message(kKeyHex + "00").find("found 66 characters"), std::string::npos);
  EXPECT_NE(message("").find("found 0"), std::string::npos);
  std::string bad = kKeyHex;
  bad[10] = 'g';
  EXPECT_NE(message(bad).find("non-hex"), std::string::npos);
  EXPECT_NE(message(kKeyHex.substr(0, 32) + " " + kKeyHex.substr(33)).find("non-hex"),
            std::string::npos);
}

class KeyFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("topex_signing_key_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text, mode_t mode) {
    const fs::path p = dir_ / name;
    {
      std::ofstream f(p, std::ios::binary);
      f << text;
    }
    EXPECT_EQ(::chmod(p.c_str(), mode), 0);
    return p;
  }

  static std::string errorOf(const fs::path& p) {
    try {
      loadSigningKey(p);
    } catch (const SigningKeyError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

TEST_F(KeyFile, LoadsOwnerOnlyFiles) {
  EXPECT_EQ(loadSigningKey(write("a.key", kKeyHex + "\n", 0600)).bytes, kKey.bytes);
  EXPECT_EQ(loadSigningKey(write("b.key", kKeyHex, 0400)).bytes, kKey.bytes);
  EXPECT_EQ(loadSigningKey(write("c.key", kKeyHex, 0700)).bytes, kKey.bytes);
}

TEST_F(KeyFile, RejectsGroupOrOtherAccessNamingPathAndMode) {
  for (mode_t mode : {0644, 0640, 0620, 0604, 0602, 0666}) {
    const fs::path p = write("k.key", kKeyHex, mode);
    const std::string e = errorOf(p);
    char octal[8];
    std::snprintf(octal, sizeof octal, "%04o", static_cast<unsigned>(mode));
    EXPECT_NE(e.find(p.string()), std::string::npos) << e;
    EXPECT_NE(e.find(std::string("mode ") + octal), std::string::npos) << e;
    EXPECT_NE(e.find("group or others"), std::string::npos) << e;
  }
}

TEST_F(KeyFile, RejectsMissingDirectoriesAndBadContent) {
  const std::string missing = errorOf(dir_ / "nope.key");
  EXPECT_NE(missing.find("nope.key: cannot open signing key"), std::string::npos) << missing;
  EXPECT_NE(errorOf(dir_).find("not a regular file"), std::string::npos);
  const fs::path short_key = write("short.key", kKeyHex.substr(1), 0600);
  EXPECT_NE(errorOf(short_key).find(short_key.string() + ": a signing key is 64 hex digits"),
            std::string::npos);
  const fs::path raw = write("raw.key", std::string(32, '\x01'), 0600);  // raw bytes: not our format
  EXPECT_NE(errorOf(raw).find("64 hex digits"), std::string::npos);
  const fs::path big = write("big.key", std::string(5000, 'a'), 0600);
  EXPECT_NE(errorOf(big).find("this one is longer"), std::string::npos);
  const fs::path fifo = dir_ / "fifo.key";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(errorOf(fifo).find("not a regular file"), std::string::npos);  // and does not block
}

}  // namespace
}  // namespace topex::mavlink
