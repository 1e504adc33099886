#!/usr/bin/env bash
# Installs every Debian 12 package that skytrack's build, tests, benchmarks and demo need.
# Idempotent: packages already present are skipped. Run as root (it calls apt-get).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config ccache
  libopencv-dev libopencv-contrib-dev          # OpenCV 4.6 with contrib (tracking, video I/O)
  libeigen3-dev libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libboost-math-dev                             # chi-square and gamma functions of the consistency checks
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-matplotlib                    # success/precision plots; python3 also runs the MAVLink generator
  libsodium-dev                                 # MAVLink 2 message signing (SHA-256)
  clang-14 libclang-rt-14-dev                   # libFuzzer targets (scripts/fuzz.sh)
  libegl-dev libgl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri  # simulator: headless OpenGL on EGL (Mesa llvmpipe)
  libavcodec-dev libavformat-dev libavutil-dev libswscale-dev  # video: the H.264 RTP sender (libx264 through libavcodec, RTP muxer); the AR.Drone's PaVE frames decoded
  # video: the H.264 RTP receiver, decoded by OpenCV's GStreamer backend (udpsrc ! rtph264depay ! avdec_h264 ! appsink):
  # udpsrc, rtph264depay from -good, avdec_h264 from -libav, videoconvert and appsink from -base; -bad
  # (h264parse) and -tools (gst-launch-1.0, gst-inspect-1.0) to look at a stream by hand
  gstreamer1.0-plugins-base gstreamer1.0-plugins-good gstreamer1.0-plugins-bad gstreamer1.0-libav gstreamer1.0-tools
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null 2>&1 || { echo "install-deps: run as root (needs apt-get)" >&2; exit 1; }
  SUDO=sudo
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
