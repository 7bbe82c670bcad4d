#!/usr/bin/env bash
# Installs what lvsim needs on a fresh Debian machine (run as root; idempotent).
# - the Rust toolchain pinned in rust-toolchain.toml must already be present (it ships with the
#   machine);
# - IPOPT for crates/lvsim-trajopt: Debian's coinor-libipopt-dev (IPOPT 3.11 with MUMPS) plus
#   BLAS/LAPACK and pkg-config, installed with apt when pkg-config cannot find ipopt;
# - OpenBLAS (libopenblas0-serial), which replaces the reference BLAS/LAPACK at run time.
set -euo pipefail
if ! command -v cargo >/dev/null 2>&1; then
  echo "setup: cargo not found; install Rust (rustup) first" >&2
  exit 1
fi
if ! (command -v pkg-config >/dev/null 2>&1 && pkg-config --exists ipopt); then
  echo "setup: installing IPOPT (coinor-libipopt-dev) with apt-get" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends \
    coinor-libipopt-dev libblas-dev liblapack-dev pkg-config >/dev/null
  pkg-config --exists ipopt || { echo "setup: ipopt.pc still not found after install" >&2; exit 1; }
fi
# OpenBLAS (single-threaded build) in place of the reference BLAS/LAPACK that IPOPT's MUMPS
# calls: Debian's alternatives switch libblas.so.3 / liblapack.so.3 to it on install (7-10 %
# less CPU time per shuttle solve, measured with `perf stat` at N = 100 and 400). CasADi's
# wheel bundles OpenBLAS too, so the trajopt benchmark compares like with like.
if [ ! -e /usr/lib/x86_64-linux-gnu/openblas-serial/libblas.so.3 ]; then
  echo "setup: installing OpenBLAS (libopenblas0-serial) with apt-get" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends libopenblas0-serial >/dev/null
fi
