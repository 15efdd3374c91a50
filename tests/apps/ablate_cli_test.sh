#!/usr/bin/env bash
# CLI test of `spatialchain ablate` / `merge` and scripts/cluster/ablate-slurm.sh:
#  - three shards written into ONE folder (the GNU parallel recipe) merge to the same table and
#    lines as the unsharded run with two workers; merge writes the report page (report.html);
#  - the Slurm script, with a stand-in sbatch that runs the array tasks and the merge locally,
#    gives the same table;
#  - a grid whose cell sets a wrong value is refused with exit code 2, naming the cell and key.
set -euo pipefail
bin=$1 src=$2 work=$3
grid=$src/tests/data/ablation_tiny.yaml
rm -rf "$work" && mkdir -p "$work"
"$bin" ablate --grid "$grid" --out "$work/all" --jobs 2 --no-timing > /dev/null 2>&1
"$bin" merge "$work/all" --out "$work/m_all" > /dev/null 2>&1
for k in 1 2 3; do "$bin" ablate --grid "$grid" --shard $k/3 --out "$work/one" --no-timing > /dev/null 2>&1; done
"$bin" merge "$work/one" --out "$work/m_one" --json > /dev/null 2>&1
cmp "$work/m_all/table.md" "$work/m_one/table.md"
cmp "$work/m_all/episodes.jsonl" "$work/m_one/episodes.jsonl"
grep -q '"present": 9' "$work/m_one/table.json"
# merge writes the ablation page too; `report` rewrites it from table.json.
for f in "$work/m_all/report.html" "$work/m_one/report.html"; do
  grep -q '"kind":"ablation"' "$f" || { echo "$f: no ablation page"; exit 1; }
  grep -q '"cell":"controller.collision_form=faces"' "$f" || { echo "$f: a cell is missing"; exit 1; }
done
"$bin" report "$work/m_all" --out "$work/again.html" > /dev/null
grep -q 'ablation tiny (grid ' "$work/again.html" || { echo "report: no ablation page"; exit 1; }

cat > "$work/sbatch" <<'FAKE'
#!/usr/bin/env bash
for a in "$@"; do case $a in --wrap=*) cmd=${a#--wrap=};; --array=*) arr=${a#--array=};; esac; done
if [[ -n ${arr:-} ]]; then
  for i in $(seq 1 "${arr#1-}"); do SLURM_ARRAY_TASK_ID=$i bash -c "$cmd" > /dev/null 2>&1; done
else
  bash -c "$cmd" > /dev/null 2>&1
fi
echo 17
FAKE
chmod +x "$work/sbatch"
SBATCH=$work/sbatch SPATIALCHAIN=$bin "$src/scripts/cluster/ablate-slurm.sh" "$grid" "$work/slurm" 3 1 -- --no-timing > /dev/null 2>&1
cmp "$work/m_all/table.md" "$work/slurm/merged/table.md"

set +e
msg=$("$bin" ablate --grid "$src/tests/data/ablation_bad.yaml" --out "$work/bad" 2>&1)
rc=$?
set -e
[[ $rc -eq 2 ]] || { echo "bad grid: exit code $rc, expected 2"; exit 1; }
[[ $msg == *"cell 'typo'"*"controller.guide_distance"* ]] || { echo "bad grid message: $msg"; exit 1; }
echo "ablate CLI ok"
