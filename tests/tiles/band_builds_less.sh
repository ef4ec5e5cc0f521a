#!/usr/bin/env bash
# A tile builds what its band can see: tile 4/10 of a frame of scattered tiny
# triangles has fewer BVH nodes than the whole render (--accel bvh: trees),
# and fewer screen bin entries (the default, which bins the mesh); its merged
# set is still the whole image (tiles.tiny_triangles_spp16.50 checks the
# bytes).
# usage: band_builds_less.sh RAYCAST SCENE WORKDIR
set -euo pipefail
raycast=$1 scene=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
stat() { local key=$1; shift; "$raycast" --quiet --stats "$@" 2>&1 >/dev/null | sed -n "s/^$key: //p"; }
status=0
for what in "bvh_nodes --accel bvh" "bin_entries"; do
    read -r key args <<<"$what"
    # shellcheck disable=SC2086 # $args: zero or two words
    whole=$(stat "$key" $args "$scene" "$work/whole.bmp")
    # shellcheck disable=SC2086
    band=$(stat "$key" $args --tile 4/10 "$scene" "$work/4.tile")
    echo "$key: whole render $whole, tile 4/10 $band"
    if [[ -z $whole || -z $band ]]; then
        echo "no $key in --stats"; status=1
    elif ! ((band * 4 < whole)); then
        echo "the tile's $key is not below a quarter of the whole render's"; status=1
    fi
done
rm -rf "$work"
exit $status
