#!/bin/bash
# Session 9's call, not run (no device time was left): baseline a9a40b2 (session 8's measured tree) beside main,
# same card, same call. Measures what session 8 changed after its GPU run and session 9 added:
#  - the cull pass's tree reduction (issue 17: frame <= 2.5 ms plane, <= 3.5 ms scenario 3);
#  - the deferred lighting pass reading storage instead of uniform buffers (issue 15's lavapipe fix: must not be
#    slower on NVIDIA; compare lighting_ms of every method, base vs main);
#  - deliot2023's single LTC call under an area light (issue 20: 1rect over point <= 1.3x; it was 3.92x);
#  - quality 512^2 under the sky (issue 21) and under area lights (issue 20's glint-count ratio 0.5-2).
# Needs .carry/glints-base (a9a40b2), .carry/glints-new (main), .carry/new-commit.txt and .gl (see docs/results/README.md).
# Results: $OUT/log.txt, base.json, new.json, q.tgz (quality JSON + reports; keep the tarball small).
set -u
for f in .gl/*.deb; do dpkg -x $f / >/dev/null; done; ldconfig
export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json GLINTS_BACKEND=vulkan
B=.carry/glints-base; N=.carry/glints-new; chmod +x $B $N
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee $OUT/log.txt
echo "new = $(cat .carry/new-commit.txt)" >> $OUT/log.txt
M=none,chermain2020,deliot2023,zirr2016,kemppinen2025,kica2024
S="--size 3840x2160 --frames ${FRAMES:-12} --warmup 3 --path deferred"
run() { local name=$1 lim=$2; shift 2; local t=$(date +%s); timeout $lim "$@" >>$OUT/log.txt 2>&1; echo "$name rc=$? $(( $(date +%s)-t )) s" | tee -a $OUT/log.txt; }
run base ${TB:-120} $B bench $S --scenario 1,3,1rect --methods $M --json $OUT/base.json
run new ${TN:-120} $N bench $S --scenario 1,3,1rect --methods $M --json $OUT/new.json
mkdir -p /tmp/q
run qenv ${TQ:-90} $N quality --size 512x512 --methods none,deliot2023 --env sky,sun-only --env-only --json /tmp/q/env.json --report /tmp/q/env.md
run qarea ${TQ:-90} $N quality --size 512x512 --methods chermain2020,deliot2023,zirr2016,kemppinen2025 --light rect:0.1,rect:1.0,sphere:0.25 --json /tmp/q/area.json --report /tmp/q/area.md
rm -f $OUT/*.parts.jsonl /tmp/q/*.parts.jsonl
tar czf $OUT/q.tgz -C /tmp q 2>/dev/null
grep -v $'\r' $OUT/log.txt | grep -E 'rc=|NVIDIA|new ='
