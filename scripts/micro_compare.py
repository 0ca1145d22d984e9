#!/usr/bin/env python3
"""Interleaved speed comparison of dspbench_micro builds, and of dspbench against PyTorch.

On a shared or virtual machine the speed drifts by 10 % and more within minutes, so two
binaries timed one after the other compare the drift, not the code. This script alternates
them in rounds and reports, per benchmark and binary, the fastest and the median repetition.

  scripts/micro_compare.py ab [--rounds 3] [--filter REGEX] BIN [BIN ...]
      each round runs every BIN (dspbench_micro builds, e.g. before/after a change) once with
      --benchmark_repetitions=3; besides the fastest and median repetition it prints the median
      over rounds of each round's median divided by the first BIN's (with its range)

  scripts/micro_compare.py torch [--rounds 3] [--reference PATH] BIN
      each round runs BIN's stage-1, sampling and stage-2 cases and BM_FmaPeak, then the
      PyTorch side (scripts/torch_dsp_step.py, the same policy and step in PyTorch, with the
      variables its docstring gives) for 1 and 2 threads at obs/act 19/5 and 35/10; prints the
      per-round ratios PyTorch / ours (ours: median of 3 repetitions; PyTorch: its median of 200 steps)

Defaults: --rounds 3; ab --filter 'BM_(Stage1Step|Sample5|Stage2Step)/obs:19/act:5/threads:1';
torch --reference scripts/torch_dsp_step.py (beside this script).
"""
import argparse
import collections
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
TORCH_CASES = (("Stage1Step", "stage1_ms"), ("Sample5", "sample5_ms"), ("Stage2Step", "stage2_ms"))
SHAPES = ((19, 5), (35, 10))


def run_micro(binary, regex):
    """{run name: [real_time per repetition]} (GFLOP/s for BM_FmaPeak)."""
    out = subprocess.run([binary, "--benchmark_filter=" + regex, "--benchmark_format=json",
                          "--benchmark_repetitions=3"], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"micro_compare: {binary} exited with {out.returncode}: {out.stderr.strip()[:300]}")
    times = collections.defaultdict(list)
    for bench in json.loads(out.stdout)["benchmarks"]:
        if bench.get("run_type") != "iteration":
            continue
        value = bench["GFLOPs"] / 1e9 if "FmaPeak" in bench["run_name"] else bench["real_time"]
        times[bench["run_name"]].append(value)
    return times


def ab(args):
    results = collections.defaultdict(list)
    # Per round and binary, the median repetition: the ratio of two binaries within a round
    # cancels the drift between rounds, which is larger than most changes worth measuring.
    round_medians = collections.defaultdict(list)
    for _ in range(args.rounds):
        for binary in args.binaries:
            for name, values in run_micro(binary, args.filter).items():
                results[(name, binary)].extend(values)
                round_medians[(name, binary)].append(statistics.median(values))
    for name in sorted({name for name, _ in results}):
        print(name)
        first = round_medians[(name, args.binaries[0])]
        for binary in args.binaries:
            v = results[(name, binary)]
            ratios = [mine / ref for mine, ref in zip(round_medians[(name, binary)], first)]
            print(f"  {binary:48s} fastest {min(v):9.3f}  median {statistics.median(v):9.3f}  (n={len(v)})"
                  f"  paired ratio to the first {statistics.median(ratios):.3f}"
                  f" [{min(ratios):.3f}, {max(ratios):.3f}]")


def torch(args):
    if not os.path.exists(args.reference):
        sys.exit(f"micro_compare: no PyTorch script at {args.reference} (--reference)")
    env_common = {"OPENBLAS_CORETYPE": "SkylakeX", "ATEN_CPU_CAPABILITY": "avx512", "OMP_WAIT_POLICY": "passive",
                  "GLIBC_TUNABLES": "glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=268435456"}
    for r in range(1, args.rounds + 1):
        ours = run_micro(args.binary, "BM_FmaPeak|BM_(Stage1Step|Sample5|Stage2Step)/")
        print(f"round {r}: BM_FmaPeak {statistics.median(ours['BM_FmaPeak/real_time']):.1f} GF/s")
        for threads in (1, 2):
            for obs, act in SHAPES:
                env = dict(os.environ, OPENBLAS_NUM_THREADS=str(threads), **env_common)
                out = subprocess.run(["/usr/bin/python3", args.reference, "--threads", str(threads), "--obs", str(obs),
                                      "--act", str(act)], capture_output=True, text=True, env=env)
                if out.returncode != 0:
                    sys.exit(f"micro_compare: the PyTorch script failed: {out.stderr.strip()[-300:]}")
                reference = json.loads(out.stdout)
                for case, key in TORCH_CASES:
                    mine = statistics.median(ours[f"BM_{case}/obs:{obs}/act:{act}/threads:{threads}/real_time"])
                    print(f"  {case:11s} {obs}/{act} threads {threads}: ours {mine:7.2f} ms  "
                          f"PyTorch {reference[key]:7.2f} ms  ratio {reference[key] / mine:5.2f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    p_ab = sub.add_parser("ab", help="interleave dspbench_micro builds")
    p_ab.add_argument("--rounds", type=int, default=3)
    p_ab.add_argument("--filter", default="BM_(Stage1Step|Sample5|Stage2Step)/obs:19/act:5/threads:1")
    p_ab.add_argument("binaries", nargs="+")
    p_torch = sub.add_parser("torch", help="interleave dspbench_micro with the PyTorch reference")
    p_torch.add_argument("--rounds", type=int, default=3)
    p_torch.add_argument("--reference", default=os.path.join(HERE, "torch_dsp_step.py"))
    p_torch.add_argument("binary")
    args = parser.parse_args()
    if args.rounds < 1:
        sys.exit("micro_compare: --rounds must be at least 1")
    for binary in getattr(args, "binaries", None) or [args.binary]:
        if not os.access(binary, os.X_OK):
            sys.exit(f"micro_compare: {binary} is not an executable")
    ab(args) if args.command == "ab" else torch(args)


if __name__ == "__main__":
    main()
