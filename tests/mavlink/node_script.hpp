#pragma once
// Running the node-mavlink scripts of tools/mavlink_peer for the cross-checks: whether they can
// run here, and one run of a script over lines of input. Needs TOPEX_NODE_EXECUTABLE and
// TOPEX_SOURCE_DIR defined by the test target.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace topex::mavlink::node_script {

inline const std::filesystem::path kPeerDir =
    std::filesystem::path(TOPEX_SOURCE_DIR) / "tools" / "mavlink_peer";

// Why the cross-check cannot run here (for GTEST_SKIP), or nullopt when it can.
inline std::optional<std::string> missing() {
  const std::string node = TOPEX_NODE_EXECUTABLE;
  if (node.empty() || !std::filesystem::exists(node)) {
    return "node not found (install nodejs: tools/setup.sh does); cross-check skipped";
  }
  if (!std::filesystem::exists(kPeerDir / "node_modules" / "node-mavlink")) {
    return "node-mavlink not installed in " + kPeerDir.string() +
           " (run tools/setup.sh, or npm ci there); cross-check skipped";
  }
  return std::nullopt;
}

// Feeds `lines` to `node <script> <args>` and returns its answer lines.
inline std::vector<std::string> run(const std::string& script, const std::string& args,
                                    const std::vector<std::string>& lines) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) /
                       ("topex_" + fs::path(script).stem().string() + "_" +
                        std::to_string(::getpid()) + "_" + args.substr(0, args.find(' ')));
  fs::create_directories(dir);
  const fs::path in = dir / "in.txt";
  const fs::path out = dir / "out.txt";
  {
    std::ofstream f(in);
    for (const auto& l : lines) f << l << '\n';
  }
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "'" + std::string here.
  std::string cmd;
  for (const std::string& part :
       {std::string("'"), std::string(TOPEX_NODE_EXECUTABLE), std::string("' '"),
        (kPeerDir / script).string(), std::string("' "), args, std::string(" < '"), in.string(),
        std::string("' > '"), out.string(), std::string("'")}) {
    cmd += part;
  }
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(rc, 0) << cmd;
  std::vector<std::string> answers;
  std::ifstream f(out);
  for (std::string l; std::getline(f, l);) answers.push_back(l);
  fs::remove_all(dir);
  return answers;
}

}  // namespace topex::mavlink::node_script
