#!/usr/bin/env bash
# A study killed with SIGKILL in the middle and started again finishes with the same numbers as
# an uninterrupted run; the uninterrupted run uses 2 workers, the interrupted one 1 (results do
# not depend on the number of workers). The resumed run reuses every stage that was finished at
# the kill: it reports them as cached, and their folders and files are left as they were (same
# inodes, times and contents).
# Usage: kill_resume.sh <armxfer> <out_root>
set -euo pipefail
command -v python3 > /dev/null || { echo "python3 not installed"; exit 77; }
bin=$1
root=$2
rm -rf "$root"
mkdir -p "$root"
args=(study --quick --quiet --set study.seeds=1 --set study.reach_steps=200000 --set study.record_reach_steps=100000
      --set study.src_push_steps=300000
      --set study.scratch_push_steps=300000 --set study.finetune_push_steps=100000 --set study.finetune_reach_steps=100000
      --set study.record_episodes=20 --set study.mapping_epochs=3 --set study.eval_episodes=20)
"$bin" "${args[@]}" --out "$root/a" --name run --set study.workers=2
"$bin" "${args[@]}" --out "$root/b" --name run --set study.workers=1 &
pid=$!
# Kill it once some, but not all, stages are finished.
for _ in $(seq 1 600); do
  # The stages folder appears only once the run has started: until then find fails, and under
  # `set -e -o pipefail` that must not end this script while the run goes on in the background.
  n=$(find "$root/b/run/stages" -maxdepth 2 -name stage.json 2> /dev/null | wc -l || true)
  if (( n >= 3 )); then break; fi
  sleep 0.1
done
kill -9 "$pid" 2> /dev/null || { echo "the run ended before it could be killed"; exit 1; }
wait "$pid" 2> /dev/null || true
# Finished stages: their marker in a folder renamed into place (a kill between writing the marker
# and the rename leaves it in a .partial- folder, which the resume rebuilds).
done_before=$(find "$root/b/run/stages" -mindepth 2 -maxdepth 2 -name stage.json -not -path "*.partial-*" | wc -l)
echo "killed after $done_before finished stages"
[[ ! -e $root/b/run/summary.json ]] || { echo "summary written before the kill?"; exit 1; }
# Every finished stage folder (one with its stage.json marker) and every file in it: inode,
# modification and change times, size and SHA-256.
cat > "$root/snapshot.py" <<'PY'
import hashlib, json, os, sys
stages = sys.argv[1]
snap = {}
for name in sorted(os.listdir(stages)):
    top = os.path.join(stages, name)
    if ".partial-" in name or not os.path.isfile(os.path.join(top, "stage.json")):
        continue
    for d, dirs, files in os.walk(top):
        for f in [d] + [os.path.join(d, x) for x in files]:
            st = os.stat(f)
            entry = {"ino": st.st_ino, "mtime": st.st_mtime_ns, "ctime": st.st_ctime_ns, "size": st.st_size}
            if os.path.isfile(f):
                entry["sha256"] = hashlib.sha256(open(f, "rb").read()).hexdigest()
            else:
                entry["entries"] = sorted(os.listdir(f))
            snap[os.path.relpath(f, stages)] = entry
json.dump(snap, sys.stdout, indent=1, sort_keys=True)
PY
python3 "$root/snapshot.py" "$root/b/run/stages" > "$root/finished_at_kill.json"
resumed=$("$bin" "${args[@]}" --out "$root/b" --name run --set study.workers=1)
echo "$resumed"
ls -d "$root"/b/run/stages/*.partial-* 2> /dev/null && { echo "partial stage left behind"; exit 1; }
python3 - "$root" "$done_before" "$resumed" <<'PY'
import json, os, re, subprocess, sys
root, done_before, resumed = sys.argv[1], int(sys.argv[2]), sys.argv[3]
before = json.load(open(os.path.join(root, "finished_at_kill.json")))
after = json.loads(subprocess.run([sys.executable, os.path.join(root, "snapshot.py"), os.path.join(root, "b/run/stages")],
                                  check=True, capture_output=True, text=True).stdout)
folders = {p for p in before if os.sep not in p}
assert len(folders) == done_before, (sorted(folders), done_before)
for p, e in before.items():
    assert p in after, f"{p}: finished before the kill, gone after the resume"
    assert after[p] == e, f"{p}: changed by the resume: {e} -> {after[p]}"
# Every file of those folders was compared above; the resume added none to them.
extra = [p for p in after if p.split(os.sep)[0] in folders and p not in before]
assert not extra, f"the resume wrote into finished stages: {extra}"
timing = json.load(open(os.path.join(root, "b/run/timing.json")))
m = re.search(r"\((\d+) of (\d+) stages cached\)", resumed)
assert m, resumed
assert int(m.group(1)) == done_before == timing["cached_stages"], (m.group(0), done_before, timing)
assert int(m.group(2)) == timing["stages"] > done_before, (m.group(0), timing)
stages = [d for d in os.listdir(os.path.join(root, "b/run/stages")) if ".partial-" not in d]
assert len(stages) == timing["stages"], (len(stages), timing)
timing_a = json.load(open(os.path.join(root, "a/run/timing.json")))
assert timing_a["cached_stages"] == 0 and timing_a["stages"] == timing["stages"], (timing_a, timing)
print(f"resumed run: the {done_before} stages finished at the kill cached and untouched "
      f"({len(before)} files and folders), {timing['stages'] - done_before} run")
PY
ls "$root"/a/run/stages | grep -q "^reach-rec-s1-" || { echo "no reach-rec stage (record_reach_steps != reach_steps)"; exit 1; }
cmp "$root/a/run/summary.json" "$root/b/run/summary.json"
echo "resumed run: summary.json identical to the uninterrupted run"
