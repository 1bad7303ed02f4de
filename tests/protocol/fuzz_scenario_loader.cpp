// libFuzzer target for the host simulator's file loaders (built by run_fuzz_loaders.sh with clang,
// libFuzzer, ASan and UBSan, from host_sim's own sources; yaml-cpp, urdfdom and tinyxml are the
// system's, uninstrumented). Input: byte 0 selects the loader, the rest is the file.
//   byte 0 even: a scenario file, fj::sim::parse_scenario(text, origin), origin a file in
//                host_sim/scenarios/ so that a relative `model.urdf` resolves as for a shipped
//                scenario. Contract (scenario.hpp): it returns, or throws ScenarioError with a
//                message; the tools (fj-sim, fj-sweep, ...) catch std::exception, so another
//                std::exception is an error message too (reported once per type, not a failure).
//                A scenario that parsed is written back by to_json() (what summary.json carries
//                as `params`, and what `fj-sim --scenario summary.json` reads again): that text
//                must parse too, to the same JSON.
//   byte 0 odd:  a URDF, written to a file and read by fj::sim::load_urdf_chain(path).
//                Contract (chain_description.hpp): it returns a chain, or throws
//                std::runtime_error naming the offending element. A chain it returns has 1..7
//                moving joints, one name, link, joint, parameter vector and effort limit each,
//                and every moving link has a mass > 0.
// Anything else (a crash, a sanitizer report, an exception not derived from std::exception, an
// empty message, a broken round trip) prints what and traps.
#include <console_bridge/console.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <set>
#include <string>
#include <typeinfo>

#include <nlohmann/json.hpp>

#include "fj/sim/robots/chain_description.hpp"
#include "fj/sim/scenario.hpp"

#ifndef FJ_FUZZ_SCENARIO_DIR
#define FJ_FUZZ_SCENARIO_DIR "host_sim/scenarios"
#endif

namespace {

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "invariant violated: %s: %s\n", what, detail.c_str());
  __builtin_trap();
}

// An error message the tools print: some text.
void check_message(const std::exception& e) {
  if (e.what() == nullptr || e.what()[0] == '\0') fail("an exception without a message", typeid(e).name());
}

// Another std::exception than the documented one: fine for the tools, worth knowing once.
void note_other(const std::exception& e, const char* loader) {
  static std::set<std::string> seen;
  const std::string type = typeid(e).name();
  if (seen.insert(type).second)
    std::fprintf(stderr, "note: %s threw %s (not the documented type): %s\n", loader, type.c_str(), e.what());
}

const std::string kOrigin = std::string(FJ_FUZZ_SCENARIO_DIR) + "/fuzz-input.yaml";

void scenario(const std::string& text) {
  fj::sim::Scenario s;
  try {
    s = fj::sim::parse_scenario(text, kOrigin);
  } catch (const fj::sim::ScenarioError& e) {
    check_message(e);
    return;
  } catch (const std::exception& e) {
    check_message(e);
    note_other(e, "parse_scenario");
    return;
  } catch (...) {
    fail("parse_scenario threw something that is not a std::exception", text.substr(0, 200));
  }
  // The resolved scenario, as summary.json carries it, reads back to itself.
  std::string json;
  try {
    json = fj::sim::to_json(s).dump();
  } catch (const std::exception& e) {
    fail("to_json of a parsed scenario threw", e.what());
  }
  try {
    const fj::sim::Scenario again = fj::sim::parse_scenario(json, kOrigin);
    if (fj::sim::to_json(again).dump() != json) fail("to_json(parse(to_json(s))) != to_json(s)", json.substr(0, 400));
  } catch (const std::exception& e) {
    fail("a parsed scenario's to_json does not parse again", std::string(e.what()) + " in " + json.substr(0, 400));
  }
}

std::string urdf_path() {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr && dir[0] != '\0' ? dir : "/tmp") + "/fj-fuzz-urdf-" +
         std::to_string(static_cast<long>(getpid())) + ".urdf";
}

void urdf(const std::uint8_t* data, std::size_t size) {
  static const std::string path = urdf_path();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) fail("cannot write the URDF input to", path);
  }
  fj::sim::ChainDescription d;
  try {
    d = fj::sim::load_urdf_chain(path);
  } catch (const std::runtime_error& e) {
    check_message(e);
    return;
  } catch (const std::exception& e) {
    check_message(e);
    note_other(e, "load_urdf_chain");
    return;
  } catch (...) {
    fail("load_urdf_chain threw something that is not a std::exception", path);
  }
  const auto n = static_cast<std::size_t>(d.dof());
  if (n < 1 || n > 7) fail("a chain of 1..7 moving joints", std::to_string(n));
  if (d.joint_names.size() != n || d.link_names.size() != n || d.link_params.size() != n ||
      d.effort_limit_Nm.size() != n)
    fail("one name, link, parameter vector and effort limit per joint", std::to_string(n));
  for (std::size_t i = 0; i < n; ++i)
    if (!(d.link_params[i](0) > 0.0)) fail("every moving link has a mass > 0", d.link_names[i]);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);  // urdfdom's parse errors
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  if ((data[0] & 1) == 0) scenario(std::string(reinterpret_cast<const char*>(data + 1), size - 1));
  else urdf(data + 1, size - 1);
  return 0;
}
