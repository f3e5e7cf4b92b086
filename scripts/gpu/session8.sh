#!/bin/bash
# Session 8: baseline d0625d4 then main (.carry/new-commit.txt), same card, same call: 4K deferred scenarios 1, 3,
# repeat and the light sweep with the breakdown (issues 16, 17); rect vs point (20); s3 hybrids + chermain2021 +
# wang2020 (23, 24); scenario 1 under the sky (21); resident memory over many deferred frames (15); quality 512² (16).
set -u
for f in .gl/*.deb; do dpkg -x $f / >/dev/null; done; ldconfig
export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json GLINTS_BACKEND=vulkan
B=.carry/glints-base; N=.carry/glints-new; chmod +x $B $N
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee $OUT/log.txt
echo "new = $(cat .carry/new-commit.txt)" >> $OUT/log.txt
( . /etc/os-release; echo "$PRETTY_NAME"; which Xvfb Xorg; ldconfig -p | grep -E 'libX11.so|libxkbcommon' ) >> $OUT/log.txt 2>&1
M=none,chermain2020,deliot2023,zirr2016,wang2016,kica2024,kemppinen2025,shopf,chermain2021,wang2020,kica2024@texture
F=${FRAMES:-12}
S="--size 3840x2160 --frames $F --warmup 3 --path deferred"
run() { local name=$1 lim=$2; shift 2; local t=$(date +%s); timeout $lim "$@" >>$OUT/log.txt 2>&1; echo "$name rc=$? $(( $(date +%s)-t )) s" | tee -a $OUT/log.txt; }
# resident memory of a long deferred bench (sampled every second): is lavapipe's growth also here?
rss() { local name=$1 lim=$2; shift 2; local t=$(date +%s); "$@" >>$OUT/log.txt 2>&1 & local p=$!;
  while kill -0 $p 2>/dev/null; do echo "$name $(( $(date +%s)-t )) s $(grep VmRSS /proc/$p/status 2>/dev/null)" >> $OUT/rss.txt; sleep 1;
    [ $(( $(date +%s)-t )) -gt $lim ] && kill $p; done; wait $p; echo "$name rc=$? $(( $(date +%s)-t )) s" | tee -a $OUT/log.txt; }
run base ${TB:-120} $B bench $S --scenario 1,3,sweep --json $OUT/base.json
run new ${TN:-120} $N bench $S --scenario 1,3,repeat --methods $M --breakdown --json $OUT/new.json
run sweep ${TS:-90} $N bench $S --scenario sweep --methods none,chermain2020,deliot2023,zirr2016,kemppinen2025,wang2016,kica2024 --breakdown --json $OUT/sweep.json
run area ${TA:-40} $N bench $S --scenario 1,1rect --methods deliot2023,none --json $OUT/area.json
run hyb ${TH:-50} $N bench --size 3840x2160 --path deferred --frames 8 --warmup 2 --scenario 3 --methods deliot2023,deliot2023+kica2024,deliot2023+kica2024@early,chermain2020,chermain2020+shopf@early --json $OUT/hyb.json
run env ${TE:-40} $N bench $S --scenario 1 --env sky --methods none,deliot2023 --json $OUT/env.json
$N methods --ops > $OUT/ops.txt 2>&1
rss rssdef ${TR:-40} $N bench --size 320x180 --path deferred --frames 20000 --warmup 2 --scenario 3 --methods none
mkdir -p /tmp/q; run quality ${TQ:-60} $N quality --size 512x512 --json /tmp/q/quality.json --report /tmp/q/quality.md
tar czf $OUT/q.tgz -C /tmp q 2>/dev/null
grep -v $'\r' $OUT/log.txt | grep -E 'rc=|NVIDIA|new =|Xvfb'
