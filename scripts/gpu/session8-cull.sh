#!/bin/bash
# Session 8, second call: the cull pass's tree reduction against the same tree before it and the baseline, same card.
set -u
for f in .gl/*.deb; do dpkg -x $f / >/dev/null; done; ldconfig
export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json GLINTS_BACKEND=vulkan
B=.carry/glints-base; C=.carry/glints-cull; chmod +x $B $C
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee $OUT/log.txt
echo "new = $(cat .carry/new-commit.txt) cull = $(cat .carry/cull-commit.txt)" >> $OUT/log.txt
S="--size 3840x2160 --frames 12 --warmup 3 --path deferred --scenario 1,3"
run() { local name=$1 lim=$2; shift 2; local t=$(date +%s); timeout $lim "$@" >>$OUT/log.txt 2>&1; echo "$name rc=$? $(( $(date +%s)-t )) s" | tee -a $OUT/log.txt; }
run base 40 $B bench $S --methods none,deliot2023 --json $OUT/base.json

run cull 40 $C bench $S --methods none,deliot2023,chermain2020 --json $OUT/cull.json
run cull2 40 $C bench $S --methods none --json $OUT/cull2.json
rm -f $OUT/*.parts.jsonl
grep -v $'\r' $OUT/log.txt | grep -E 'rc=|NVIDIA|new ='
