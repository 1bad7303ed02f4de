#!/usr/bin/env bash
# Installs, from Debian's packages, whatever a group needs and the machine lacks.
# Idempotent: a package already installed is left alone; nothing runs apt when nothing is missing.
# Usage: toolchain/setup.sh [demo|test]
#   demo  what `make demo` needs: the compiler, CMake, Eigen, the YAML, JSON, CLI, URDF and INI
#         libraries that fj-sim links, python3 with numpy and matplotlib for the figures.
#   test  (default; `make test`, `make bench`, `.ci/run`) the demo's packages and every test
#         tier's: GoogleTest, Google Benchmark, NLopt, Ceres, MuJoCo, pybind11, the CAN tools, the
#         ARM toolchain and QEMU, User-Mode Linux, Slurm; and the QEMU guest's kernel.
set -euo pipefail

group=${1:-test}
case "$group" in
  demo|test) ;;
  *) echo "setup: unknown group '$group' (groups: demo, test)" >&2; exit 2 ;;
esac

# fj-sim and the figures (host-release configures with only these: the test tiers' packages
# are optional there, CMake names each one that is missing).
# (libinih-dev: fj-sim reads the CANopen scenarios' bus files and EDS, hardware.cia402_boot_bus.)
demo_pkgs=(cmake make ninja-build g++ libeigen3-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
           liburdfdom-dev libinih-dev python3 python3-matplotlib python3-numpy)

# The test tiers (group test only from here): GoogleTest, Google Benchmark and cyclictest.
core_pkgs=(libbenchmark-dev rt-tests libgtest-dev libgmock-dev
           python3-dev pybind11-dev python3-pytest python3-yaml)
# (python3-dev, pybind11-dev: the `flexjoint` Python package; python3-pytest: its tests.)
# The CAN tests: clang and its libFuzzer runtime for the frame decoders' fuzz run
# (tests/protocol/run_fuzz.sh), python-can and canmatrix for the DBC cross-checks and candump
# decoding; SocketCAN where the host kernel has no CAN: a QEMU guest running Debian's own kernel
# (toolchain/vm-run; the kernel is unpacked below, not installed), or User-Mode Linux
# (toolchain/uml-run, on request).
can_pkgs=(clang libclang-rt-14-dev python3-can python3-canmatrix
          user-mode-linux kmod iproute2 can-utils qemu-system-x86 busybox-static bc)
# Cortex-M cross build and processor-in-the-loop under QEMU; python3-yaml reads the
# scenario YAML when the PIL config header is generated.
mcu_pkgs=(gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm
          python3-yaml)

# The sweep as a Slurm job array on a single-node cluster started by the test
# (tools/slurm/single_node.sh).
cluster_pkgs=(slurm-wlm munge)
# Serial arms from a URDF: urdfdom (a demo package) parses the URDF, MuJoCo is the independent
# dynamics engine the generic model is checked against; NLopt optimises fj-excite's
# excitation trajectories.
robot_pkgs=(libmujoco-dev libnlopt-dev)
# fj-identify: Ceres fits the physically consistent (log-Cholesky) inertials to the estimate.
identify_pkgs=(libceres-dev)

want=("${demo_pkgs[@]}")
if [ "$group" = test ]; then
  want+=("${core_pkgs[@]}" "${can_pkgs[@]}" "${mcu_pkgs[@]}" "${cluster_pkgs[@]}" "${robot_pkgs[@]}"
         "${identify_pkgs[@]}")
fi

missing=()
for p in "${want[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
updated=0
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#want[@]} packages of group $group present"
else
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  updated=1
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The demo needs nothing more.
[ "$group" = test ] || exit 0

# The guest kernel for toolchain/vm-run: Debian's current amd64 kernel package (the one
# linux-image-amd64 depends on), unpacked with dpkg -x into a cache directory: nothing on the
# host's /boot or /lib/modules changes and no install script runs.
kdir=${FJ_GUEST_KERNEL_DIR:-/var/cache/flexjoint/guest-kernel}
if ! ls "$kdir"/boot/vmlinuz-* >/dev/null 2>&1; then
  [ $updated = 1 ] || $SUDO apt-get update -qq
  kpkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/ {print $2; exit}')
  [ -n "$kpkg" ] || { echo "setup: cannot resolve linux-image-amd64 to a kernel package" >&2; exit 1; }
  echo "setup: unpacking $kpkg into $kdir (the QEMU guest's kernel)"
  tmp=$(mktemp -d)
  (cd "$tmp" && chmod 777 . && apt-get download -qq "$kpkg")
  $SUDO mkdir -p "$kdir.new"
  $SUDO dpkg -x "$tmp"/"$kpkg"_*.deb "$kdir.new"
  rm -rf "$tmp"
  $SUDO rm -rf "$kdir"
  $SUDO mv "$kdir.new" "$kdir"
fi

# Installed is not yet usable: check what the tests' own probes need, so a broken package shows
# here rather than as a skipped test (the fuzz run: clang++ linking libFuzzer with ASan and
# UBSan; the DBC cross-checks and candump decoding: Debian's python3 importing python-can and
# canmatrix). A warning; under CI=true, where no test may skip, an error.
problems=()
/usr/bin/python3 -c 'import can, canmatrix.formats, yaml' >/dev/null 2>&1 ||
  problems+=("/usr/bin/python3 cannot import can, canmatrix and yaml (python3-can, python3-canmatrix, python3-yaml)")
probe=$(mktemp -d)
printf '%s\n' '#include <cstddef>' '#include <cstdint>' \
  'extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }' > "$probe/p.cpp"
clang++ -std=c++20 -fsanitize=fuzzer,address,undefined "$probe/p.cpp" -o "$probe/p" >/dev/null 2>&1 ||
  problems+=("clang++ cannot link -fsanitize=fuzzer,address,undefined (clang, libclang-rt-14-dev)")
rm -rf "$probe"
for p in "${problems[@]}"; do echo "setup: $p: the tests that need it will skip" >&2; done
if [ ${#problems[@]} -gt 0 ] && [ "${CI:-}" = true ]; then
  echo "setup: CI=true, where no test may skip: failing" >&2
  exit 1
fi
