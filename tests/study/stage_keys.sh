#!/usr/bin/env bash
# The stage keys of `armxfer study` follow the configuration exactly: `study --quick --plan` is run
# once as a baseline and once for every key `--set` accepts (the keys the plan itself lists, so a
# new field cannot be skipped), and the stages whose key changed must be exactly those that the
# field affects, directly or through their inputs. The fields' direct effects and the stages'
# inputs are declared below from the study's design, not read from the program. --plan must run
# nothing and write nothing, and must report a finished stage as cached.
# Usage: stage_keys.sh <armxfer> <work_dir>
set -euo pipefail
bin=$1
root=$2
rm -rf "$root"
mkdir -p "$root"
if ! command -v python3 > /dev/null; then echo "python3 not installed"; exit 77; fi
python3 - "$bin" "$root" <<'PY'
import os, re, subprocess, sys, time

BIN, ROOT = sys.argv[1], sys.argv[2]
OUT = os.path.join(ROOT, "results")  # --out of every plan: must never be created
slowest = 0.0


def run(args):
    global slowest
    t0 = time.monotonic()
    p = subprocess.run([BIN, "study", "--quick", "--plan"] + args, capture_output=True, text=True, timeout=60)
    slowest = max(slowest, time.monotonic() - t0)
    return p


def plan(sets, out=OUT, name=None):
    """The stages (name -> key, cached, after) and settings (key -> value) --plan prints."""
    args = ["--out", out] + (["--name", name] if name else [])
    for s in sets:
        args += ["--set", s]
    p = run(args)
    assert p.returncode == 0, f"--plan {' '.join(args)}: exit {p.returncode}: {p.stderr}"
    assert p.stderr == "", f"--plan {' '.join(args)} wrote to stderr: {p.stderr}"
    stages, settings, header = {}, {}, []
    for line in p.stdout.splitlines():
        f = line.split(" ")
        if line.startswith("#"):
            header.append(line)
        elif f[0] == "stage" and len(f) == 5:
            n, key, state, after = f[1:]
            assert re.fullmatch(r"[0-9a-f]{16}", key), line
            assert state in ("cached", "run"), line
            assert n not in stages, f"stage {n} listed twice"
            stages[n] = {"key": key, "cached": state == "cached", "after": set() if after == "-" else set(after.split(","))}
        elif f[0] == "set" and "=" in line:
            k, v = line[4:].split("=", 1)
            assert k not in settings, f"key {k} listed twice"
            settings[k] = v
        else:
            raise AssertionError(f"unexpected --plan line: {line!r}")
    assert len(header) == 1 and f" {len(stages)} stages " in header[0], header
    for n, s in stages.items():
        assert s["after"] <= set(stages), f"{n} waits for unknown stages {s['after'] - set(stages)}"
    return stages, settings


# ---- the study's design: stages, their inputs, and what each setting feeds --------------------

LEARNED = ["time", "dtw", "kinematic"]
MAPPED = ["naive", "time", "dtw", "kinematic", "analytic"]  # transferred through a mapping
TASKS = ["reach", "push"]


def design(settings):
    """Every stage of the configuration -> the stages whose outputs (and keys) it uses."""
    first, seeds = int(settings["study.first_seed"]), int(settings["study.seeds"])
    # A target Reach policy of its own records the aligned episodes unless its budget is the
    # Reach baseline's, which then records.
    own_recorder = int(settings["study.record_reach_steps"]) != int(settings["study.reach_steps"])
    g = {}
    for s in range(first, first + seeds):
        n = lambda kind: f"{kind}-s{s}"
        g[n("reach-src")] = []
        g[n("reach-dst")] = []
        if own_recorder:
            g[n("reach-rec")] = []
        g[n("record")] = [n("reach-src"), n("reach-rec" if own_recorder else "reach-dst")]
        for m in LEARNED:
            g[n(f"map-{m}")] = [n("record")]
        g[n("push-src")] = []
        g[n("push-scratch")] = []
        for t in TASKS:
            for m in MAPPED:
                g[n(f"xfer-{t}-{m}")] = [n(f"{t}-src")] + ([n(f"map-{m}")] if m in LEARNED else [])
        if settings["study.unn"] == "true":  # the UNN baseline's stages
            g[n("unn-reach-src")] = []
            g[n("unn-push-src")] = [n("unn-reach-src")]  # its frozen encoder and decoder
            g[n("unn-align")] = [n("unn-reach-src"), n("record")]
            g[n("xfer-reach-unn")] = [n("unn-align")]
            g[n("xfer-push-unn")] = [n("unn-align"), n("unn-push-src")]
    return g


def kind(stage):
    return re.sub(r"-s\d+$", "", stage)


MLP_PPO = {"reach-src", "reach-dst", "reach-rec", "push-src", "push-scratch"}  # PPO from scratch
UNN_PPO = {"unn-reach-src", "unn-push-src"}
FINETUNE = {f"xfer-{t}-{m}" for t in TASKS for m in MAPPED}  # PPO through a mapping
UNN_FINETUNE = {f"xfer-{t}-unn" for t in TASKS}
EVALUATED = MLP_PPO | UNN_PPO | FINETUNE | UNN_FINETUNE  # every PPO stage: trains and evaluates
MAPS = {f"map-{m}" for m in LEARNED}
PUSH = lambda kinds: {k for k in kinds if k.startswith("xfer-push-")}
REACH = lambda kinds: {k for k in kinds if k.startswith("xfer-reach-")}

# The stage kinds each setting feeds directly (their inputs' keys carry it further).
EFFECTS = {
    "study.seeds": set(),       # only which seeds exist: a seed's stages do not depend on the others'
    "study.first_seed": set(),  # the same (it renames the seeds)
    "study.workers": set(),     # parallelism: results do not depend on it
    "study.reach_steps": {"reach-src", "reach-dst", "unn-reach-src"},
    "study.record_reach_steps": {"reach-rec"},
    "study.src_push_steps": {"push-src", "unn-push-src"},
    "study.scratch_push_steps": {"push-scratch"},
    "study.finetune_push_steps": PUSH(FINETUNE | UNN_FINETUNE),
    "study.finetune_reach_steps": REACH(FINETUNE | UNN_FINETUNE),
    "study.eval_points": EVALUATED,
    "study.eval_episodes": EVALUATED,
    "study.eval_seed": EVALUATED,
    "study.record_episodes": {"record"},
    "study.unn": set(),  # only whether the UNN's stages exist: no other stage reads them
    "study.mapping_epochs": MAPS,
    "study.mapping_restarts": MAPS,
    "study.kinematic_weight": {"map-kinematic"},
    "study.kinematic_samples": {"map-kinematic"},
    "study.refine_iterations": {"map-kinematic"},
    "study.refine_action": {"map-kinematic"},
    "study.freeze_source": FINETUNE,  # the UNN transfer freezes its task module whatever this says
    "study.finetune_learning_rate": FINETUNE | UNN_FINETUNE,
    "study.finetune_critic_warmup": FINETUNE | UNN_FINETUNE,
    "study.finetune_freeze_mapping": {f"xfer-{t}-{m}" for t in TASKS for m in LEARNED},  # only learned mappings have networks
    # ppo.*: every PPO stage unless said here.
    "ppo.learning_rate": MLP_PPO | UNN_PPO,             # fine-tuning: study.finetune_learning_rate
    "ppo.critic_warmup_iterations": MLP_PPO | UNN_PPO,  # fine-tuning: study.finetune_critic_warmup
    "ppo.normalize_obs": MLP_PPO,  # UNN policies see raw observations; a fine-tuned chain normalises nothing itself
    # mapping.*: the three learned mappings.
    # arm.*: the stages that train or evaluate on that arm (the record, the fits and the UNN's
    # alignment and transfer follow through their inputs).
    "arm.source.lengths": {"reach-src", "push-src", "unn-reach-src", "unn-push-src"},
    "arm.target.lengths": {"reach-dst", "reach-rec", "push-scratch"} | FINETUNE,
}
# The keys the study decides itself: refused by --set (with what to set instead), absent from the plan.
OWNED = {
    "ppo.total_timesteps": "study.*_steps", "ppo.seed": "study seed", "ppo.threads": "study.workers",
    "mapping.epochs": "study.mapping_epochs", "mapping.restarts": "study.mapping_restarts",
    "mapping.seed": "study seed", "mapping.w_kinematic": "study.kinematic_weight",
    "mapping.kinematic_samples": "study.kinematic_samples", "mapping.conditioned_action": "kinematic mapping",
    "mapping.refine_iterations": "study.refine_iterations", "mapping.refine_action": "study.refine_action",
}


def effects(key):
    if key in EFFECTS:
        return EFFECTS[key]
    if key.startswith("ppo."):
        return EVALUATED
    if key.startswith("mapping."):
        return MAPS
    raise AssertionError(f"no declared effect for {key}")


# A different valid value for every key --set accepts (several overrides where one needs another).
NEW = {
    "study.seeds": "3", "study.first_seed": "2", "study.workers": "1",
    "study.reach_steps": "500000", "study.record_reach_steps": "500000", "study.src_push_steps": "1500000",
    "study.scratch_push_steps": "1500000", "study.finetune_push_steps": "300000", "study.finetune_reach_steps": "100000",
    "study.eval_points": "3", "study.eval_episodes": "40", "study.eval_seed": "999", "study.record_episodes": "50", "study.unn": "false",
    "study.mapping_epochs": "10", "study.mapping_restarts": "1", "study.kinematic_weight": "50",
    "study.kinematic_samples": "512", "study.refine_iterations": "1", "study.refine_action": "false",
    "study.freeze_source": "true", "study.finetune_learning_rate": "0.0002", "study.finetune_critic_warmup": "5",
    "study.finetune_freeze_mapping": "false",
    "ppo.num_envs": "32", "ppo.n_steps": "128", "ppo.epochs": "3",
    "ppo.minibatch_size": "256", "ppo.learning_rate": "0.0005", "ppo.anneal_lr": "false", "ppo.gamma": "0.98",
    "ppo.gae_lambda": "0.9", "ppo.clip_coef": "0.1", "ppo.clip_vloss": "true", "ppo.ent_coef": "0",
    "ppo.vf_coef": "0.25", "ppo.max_grad_norm": "1", "ppo.target_kl": "0.05", "ppo.norm_adv": "false",
    "ppo.normalize_obs": "false", "ppo.init_log_std": "-1", "ppo.critic_warmup_iterations": "2",
    "ppo.grad_chunks": "4",
    "mapping.batch_size": "128", "mapping.learning_rate": "0.001",
    "mapping.final_lr_fraction": "0.5", "mapping.w_pair": "2", "mapping.w_cycle": "0.5",
    "mapping.validation_fraction": "0.3", "mapping.max_grad_norm": "2",
    "arm.source.lengths": "0.6,0.4", "arm.target.lengths": "0.4,0.35,0.25",
}


def closure(start, graph):
    """`start` and every stage of `graph` that uses one of them, directly or not."""
    out = set(start)
    grew = True
    while grew:
        grew = False
        for s, inputs in graph.items():
            if s not in out and any(i in out for i in inputs):
                out.add(s)
                grew = True
    return out


base_cache = {}


def check(overrides, base=()):
    """Plans `base` and `base + overrides` and checks stages, inputs and changed keys."""
    base = tuple(base)
    if base not in base_cache:
        base_cache[base] = plan(list(base))
    b_st, b_set = base_cache[base]
    n_st, n_set = plan(list(base) + list(overrides))
    keys = [o.split("=", 1)[0] for o in overrides]
    # The overrides reached the study and nothing else moved.
    moved = {k for k in n_set if n_set[k] != b_set[k]}
    want = set(keys)
    assert moved == want, f"{overrides}: settings that changed {sorted(moved)}, expected {sorted(want)}"
    gb, gn = design(b_set), design(n_set)
    for st, g, what in ((b_st, gb, "baseline"), (n_st, gn, str(overrides))):
        assert set(st) == set(g), f"{what}: stages {sorted(set(st) ^ set(g))} differ from the design"
        for s in st:
            assert st[s]["after"] == set(g[s]), f"{what}: {s} waits for {sorted(st[s]['after'])}, design: {sorted(g[s])}"
    common = set(b_st) & set(n_st)
    changed = {s for s in common if b_st[s]["key"] != n_st[s]["key"]}
    direct = set().union(*[effects(k) for k in keys])
    rewired = {s for s in common if set(gb[s]) != set(gn[s])}  # an input replaced by another stage
    start = {s for s in gn if kind(s) in direct} | (set(gn) - set(gb)) | rewired
    expect = closure(start, gn) & common
    assert changed == expect, (f"{overrides}: keys changed but not expected: {sorted(changed - expect)}; "
                               f"expected but unchanged: {sorted(expect - changed)}")
    added, removed = sorted(set(n_st) - set(b_st)), sorted(set(b_st) - set(n_st))
    print(f"ok: {' '.join(overrides) or 'baseline'}: {len(changed)} of {len(common)} keys changed"
          + (f", {len(added)} stages added" if added else "") + (f", {len(removed)} removed" if removed else ""))
    return changed


# ---- the baseline ------------------------------------------------------------------------------

b_st, b_set = plan([])
assert len(b_st) == 46, f"the quick study has 2 seeds x 23 stages, --plan lists {len(b_st)}"
assert not any(s["cached"] for s in b_st.values()), "a stage is cached in an empty results directory"
assert plan([]) == (b_st, b_set), "two --plan runs of one configuration differ"
assert len({s["key"] for s in b_st.values()}) == len(b_st), "two stages share a key"
# The key does not depend on where the results go (a results folder can be moved or renamed).
assert plan([], out=os.path.join(ROOT, "elsewhere"), name="other")[0] == b_st
# --set accepts study.*, ppo.*, mapping.* and the arm.* lengths, and refuses task.* (the study's tasks are fixed).
for prefix in ("study.", "ppo.", "mapping."):
    assert any(k.startswith(prefix) for k in b_set), f"--plan lists no {prefix} key"
assert set(k.split(".")[0] for k in b_set) == {"study", "ppo", "mapping", "arm"}, sorted(b_set)
p = run(["--out", OUT, "--set", "task.eps=0.03"])
assert p.returncode != 0 and "task.eps=0.03" in p.stderr, (p.returncode, p.stderr)
# The keys the study decides itself are refused, naming what to set instead, and not listed.
for key, instead in OWNED.items():
    assert key not in b_set, f"--plan lists {key}, which the study sets itself"
    p = run(["--out", OUT, "--set", f"{key}=1"])
    assert p.returncode != 0 and f"the study sets {key} itself" in p.stderr and instead in p.stderr, (key, p.returncode, p.stderr)
# Every key the study accepts has a test value here, and only those.
assert set(NEW) == set(b_set), (f"keys without a test value: {sorted(set(b_set) - set(NEW))}; "
                                f"test values for unknown keys: {sorted(set(NEW) - set(b_set))}")

# ---- every key, one at a time -----------------------------------------------------------------

def differs(new, old):
    try:
        return float(new) != float(old)
    except ValueError:
        return new != old

none_changed = []
for key in b_set:
    overrides = NEW[key] if isinstance(NEW[key], list) else [f"{key}={NEW[key]}"]
    for o in overrides:
        k, v = o.split("=", 1)
        assert differs(v, b_set[k]), f"test value {o} is the baseline's"
    if not check(overrides):
        none_changed.append(key)
print("keys that change no stage key:", " ".join(none_changed))

# ---- the recording policy and the seeds -------------------------------------------------------

own = ["study.record_reach_steps=300000"]  # a target Reach policy of its own records
check(["study.reach_steps=500000", "study.record_reach_steps=500000"])  # equal budgets: the baseline still records
check(["study.record_reach_steps=400000"], base=own)
check(["study.record_reach_steps=600000"], base=own)  # back to the baseline recording
check(["study.reach_steps=400000"], base=own)
check(["study.seeds=1"])
check(["study.first_seed=3", "study.seeds=1"])
check(["study.first_seed=2", "study.seeds=3"])
s3 = plan(["study.seeds=3"])[0]
s_first2 = plan(["study.first_seed=2"])[0]
for n, s in b_st.items():
    assert s3[n]["key"] == s["key"], f"adding a seed changed {n}"
    if n.endswith("-s2"):
        assert s_first2[n]["key"] == s["key"], f"study.first_seed=2 changed seed 2's {n}"

# ---- cached stages, and nothing written -------------------------------------------------------

assert not os.path.exists(OUT), f"--plan created {OUT}"
cache = os.path.join(ROOT, "cache")
st = plan([], out=cache)[0]
assert not os.path.exists(cache), f"--plan created {cache}"
stages = os.path.join(cache, "quick", "stages")
done = "xfer-push-dtw-s2"
os.makedirs(os.path.join(stages, f"{done}-{st[done]['key']}"))
open(os.path.join(stages, f"{done}-{st[done]['key']}", "stage.json"), "w").write("{}\n")
os.makedirs(os.path.join(stages, f"record-s1-{st['record-s1']['key']}"))  # no stage.json: unfinished
os.makedirs(os.path.join(stages, "reach-src-s1-0123456789abcdef"))  # another configuration's
open(os.path.join(stages, "reach-src-s1-0123456789abcdef", "stage.json"), "w").write("{}\n")


def snapshot(d):
    return sorted((os.path.relpath(os.path.join(r, f), d), os.stat(os.path.join(r, f)).st_mtime_ns)
                  for r, ds, fs in os.walk(d) for f in ds + fs)


before = snapshot(cache)
st = plan([], out=cache)[0]
assert {n for n, s in st.items() if s["cached"]} == {done}, sorted(n for n, s in st.items() if s["cached"])
assert snapshot(cache) == before, "--plan changed the results directory"
print(f"ok: --plan writes nothing and reports cached stages; slowest --plan {slowest:.3f} s")
assert slowest < 5, f"a --plan run took {slowest:.1f} s"
PY
echo "stage_keys: OK"
