#!/bin/sh
# tools/run.sh — README command 1: install what is missing, build, and start the server on the
# best Vulkan device (lavapipe on a machine without a GPU). Extra arguments go to `serve`
# (e.g. --port 9000, --listen 0.0.0.0, --token T).
set -eu
cd "$(dirname "$0")/.."
sh tools/setup.sh
mkdir -p out
./build/server/nocturne render preset=closeup -o out/first-light.png
echo "run: a first frame is in $(pwd)/out/first-light.png; starting the server"
exec ./build/server/nocturne serve "$@"
