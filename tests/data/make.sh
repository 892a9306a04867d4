#!/bin/sh
# Regenerates the compressed glTF test files from potroll's own beaker sample.
# Needs python3 and the glTF Transform CLI (`npm install -g @gltf-transform/cli`, 4.5.1 here).
set -e
cd "$(dirname "$0")"
python3 obj2glb.py ../../samples/beaker.obj ../../samples/beaker.png beaker.glb
gltf-transform draco beaker.glb beaker.draco.glb
gltf-transform meshopt beaker.glb beaker.meshopt.glb
gltf-transform quantize beaker.glb beaker.quantize.glb
gltf-transform webp beaker.glb beaker.webp.glb
gltf-transform unlit beaker.glb beaker.unlit.glb
