#!/usr/bin/env bash
# A tile builds its trees over what its band can see: tile 4/10 of a frame of
# scattered tiny triangles has fewer BVH nodes than the whole render, and its
# merged set is still the whole image (tiles.tiny_triangles_spp16.50 checks
# the bytes).
# usage: band_builds_less.sh RAYCAST SCENE WORKDIR
set -euo pipefail
raycast=$1 scene=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
nodes() { "$raycast" --quiet --stats "$@" 2>&1 >/dev/null | sed -n 's/^bvh_nodes: //p'; }
whole=$(nodes "$scene" "$work/whole.bmp")
band=$(nodes --tile 4/10 "$scene" "$work/4.tile")
rm -rf "$work"
echo "bvh_nodes: whole render $whole, tile 4/10 $band"
[[ -n $whole && -n $band ]] || { echo "no bvh_nodes in --stats"; exit 1; }
((band * 4 < whole)) || { echo "the tile's trees are not smaller than a quarter of the whole render's"; exit 1; }
