#!/usr/bin/env bash
# Installs petune's build and test dependencies from Debian 12 packages.
# Idempotent: does nothing (and needs no network) when all are present.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config gfortran
  libeigen3-dev nlohmann-json3-dev libcli11-dev
  libslicot-dev liblapack-dev libblas-dev libspectra-dev
  libnlopt-dev libnlopt-cxx-dev libceres-dev coinor-libipopt-dev libpagmo-dev
  libsqlite3-dev libgtest-dev libbenchmark-dev gnuplot-nox
  # MPI evaluation (PETUNE_WITH_MPI, docs/cluster.md) and its mpirun tests.
  libopenmpi-dev openmpi-bin
  # The single-node Slurm cluster of the slurm tests (tests/slurm, docs/cluster.md):
  # slurmctld, slurmd and the client commands, and munge for their credentials.
  slurm-wlm munge
  # The slurm tests read the journals (run.sqlite) with the sqlite3 shell.
  sqlite3
  # tests/cli/test_cli_usage.cpp: the generated man page through groff and man.
  groff-base man-db
  # The Python module (python/) and its tests (tests/python).
  pybind11-dev python3-dev python3-numpy python3-pytest python3-scipy
  # TuneResult.to_pandas() (optional at run time; its tests need it).
  python3-pandas
  # tests/report: report.html opened in headless Chromium, driven by Selenium.
  chromium chromium-driver python3-selenium
  # scripts/sanitize.sh: clang with libFuzzer and the sanitizer runtimes
  # (libclang-rt-14-dev is only recommended by clang-14), llvm-symbolizer.
  clang-14 libclang-rt-14-dev llvm-14
  # The exported controller cross-compiled for a Cortex-M4F and run on QEMU's
  # mps2-an386 (tests/codegen/test_export_c.cpp, scripts/cortex-m4-sizes.sh).
  gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "petune: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
# Daemon packages (munge, slurmctld, slurmd) start their services when
# installed; the tests start their own and nothing may run afterwards. Where
# no policy-rc.d forbids it (Docker images have one), one is put in place for
# the installation and removed after it: invoke-rc.d then starts nothing, with
# or without systemd.
POLICY=/usr/sbin/policy-rc.d
if [ ! -e "$POLICY" ]; then
  trap '$SUDO rm -f "$POLICY"' EXIT
  printf '#!/bin/sh\n# petune: scripts/install-deps.sh, removed after the installation\nexit 101\n' |
    $SUDO tee "$POLICY" >/dev/null
  $SUDO chmod 755 "$POLICY"
fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
