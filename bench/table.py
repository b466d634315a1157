"""Prints the tables of docs/benchmarks.md from one bench run: criterion medians
($TARGET/criterion/<group>/<row>/new/estimates.json), the interleaved run
($TARGET/interleaved.tsv), callgrind counts ($TARGET/callgrind/instructions.tsv), and
the outputs of solve_throughput.sh and build_times.sh when present.

Usage: table.py TARGET_DIR [--docs docs/benchmarks.md] (bench/run.sh calls it; with
--docs it also rewrites the results block of that file)."""

import json
import os
import platform
import subprocess
import sys
import time

ROWS = [
    ("reference", "reference solver (rps3-reference)"),
    ("generated_rust", "generated Rust, safe API (rps3-generated)"),
    ("generated_rust_kernel", "generated Rust, raw kernel"),
    ("generated_c_kernel", "generated C kernel (cc -O3)"),
    ("casadi_c", "CasADi 3.8 SX + CSE, as written (J̄ = J2A inv(JA)), C (cc -O3)"),
    ("casadi_structured_c", "CasADi 3.8 SX + CSE, structured (-JA^-T J2A^T Σ J_b^T W_b), C (cc -O3)"),
]
# Rows of the instruction table only (bench/callgrind.sh): the parameter-hoisted C kernel at
# the baseline target and with AVX2, the CPU-dispatched Rust kernel behind the checked
# functions, and the structured CasADi peer with AVX2 (the fair peer of the AVX2 rows).
IR_ROWS = [
    ("generated_c_prepared", "generated C kernel, parameter-hoisted (cc -O3)"),
    ("generated_c_prepared_v3", "generated C kernel, parameter-hoisted (cc -O3 -march=x86-64-v3)"),
    ("generated_rust_dispatched", "generated Rust, parameter-hoisted kernel, CPU-dispatched (AVX2+FMA here)"),
    ("casadi_structured_c_v3", "CasADi structured, C (cc -O3 -march=x86-64-v3)"),
]
# The CasADi formulations; every ratio "vs CasADi" is taken against the best of them under
# the measure of its column (fastest, fewest instructions).
PEERS = ["casadi_c", "casadi_structured_c"]
PEER_LABEL = {"casadi_c": "as written", "casadi_structured_c": "structured"}
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GROUPS = [("inverse", "inverse_dynamics"), ("forward", "forward_dynamics")]


def median_ns(target, group, row):
    path = os.path.join(target, "criterion", group, row, "new", "estimates.json")
    try:
        with open(path) as f:
            return json.load(f)["median"]["point_estimate"]
    except (OSError, KeyError, ValueError):
        return None


def instructions(target):
    counts = {}
    path = os.path.join(target, "callgrind", "instructions.tsv")
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                row, kernel, per, self_ = line.rstrip("\n").split("\t")
                counts[(row, kernel)] = (int(per), int(self_))
    return counts


def fmt_ns(x):
    return "—" if x is None else (f"{x:,.0f}" if x >= 100 else f"{x:.1f}")


def ratio(a, b):
    return "—" if a is None or b is None else f"{a / b:.2f}x"


def machine():
    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    cc = subprocess.run(["cc", "--version"], capture_output=True, text=True).stdout.splitlines()[:1]
    rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}; {rustc}; {cc[0] if cc else 'cc ?'}"


def interleaved(target):
    """{(group, row): (median ns, speed-up vs reference, {peer: speed-up vs that peer})}
    from the TSV of benches/interleaved.rs (a header line names the columns)."""
    rows = {}
    path = os.path.join(target, "interleaved.tsv")
    if os.path.exists(path):
        with open(path) as f:
            header = f.readline().rstrip("\n").split("\t")
            peers = [h[3:] for h in header[4:]]
            for line in f:
                group, row, ns, vs_ref, *vs_peers = line.rstrip("\n").split("\t")
                num = lambda x: None if x == "-" else float(x)
                rows[(group, row)] = (float(ns), num(vs_ref), {p: num(v) for p, v in zip(peers, vs_peers)})
    return rows


def best_peer(value):
    """The CasADi row with the smallest value(row) (ns or instructions), or None."""
    found = [(value(p), p) for p in PEERS if value(p) is not None]
    return min(found)[1] if found else None


def inter_best(inter, group):
    return best_peer(lambda p: inter.get((group, p), (None,))[0])


def inter_vs_best(inter, group, row):
    """(speed-up of row vs the fastest CasADi row in the interleaved run, that row)."""
    best = inter_best(inter, group)
    entry = inter.get((group, row))
    return (None if entry is None or best is None else entry[2].get(best)), best


def x(v):
    return "—" if v is None else f"{v:.2f}x"


BEGIN = "<!-- results: bench/run.sh --docs rewrites this block -->"
END = "<!-- end of results -->"


def splice(doc, text):
    """Replaces the results block of doc with text; writes a temporary file and renames it."""
    with open(doc) as f:
        old = f.read()
    if BEGIN not in old or END not in old:
        sys.exit(f"error: {doc}: no results block ({BEGIN} ... {END})")
    head, rest = old.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    tmp = doc + ".tmp"
    with open(tmp, "w") as f:
        f.write(head + BEGIN + "\n\n" + text.rstrip() + "\n\n" + END + tail)
    os.replace(tmp, doc)


def main():
    args = sys.argv[1:]
    if len(args) not in (1, 3) or (len(args) == 3 and args[1] != "--docs"):
        sys.exit("usage: table.py TARGET_DIR [--docs docs/benchmarks.md]")
    if len(args) == 3:
        import contextlib
        import io
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            tables(args[0])
        print(buf.getvalue(), end="")
        splice(args[2], buf.getvalue())
    else:
        tables(args[0])


def emit_ops(target, kernel):
    path = os.path.join(target, "emit_stats.txt")
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                parts = line.split()
                if len(parts) > 2 and parts[0] == kernel and parts[2] == "ops":
                    return int(parts[1])
    return None


PEER_FUNCTION = {"casadi_c": "casadi", "casadi_structured_c": "casadi_structured"}


def peer_ops(peer, kernel):
    path = os.path.join(os.environ.get("RPS3_PEER_DIR", os.path.join(ROOT, "target", "peer")), "stats.txt")
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                if line.startswith(f"{PEER_FUNCTION[peer]}_{kernel}:"):
                    return int(line.split()[1])
    return None


def tsv_rows(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [line.rstrip("\n").split("\t") for line in f if line.strip()]


def targets(target):
    """One line per target of issue 16 (and the standing ones of issues 3, 7 and 12): measured,
    goal, met. Every comparison with CasADi is against its best formulation under that measure."""
    counts = instructions(target)
    inter = interleaved(target)
    lines = []

    def add(what, measured, goal, ok):
        verdict = "—" if ok is None else ("met" if ok else "**not met**")
        lines.append(f"| {what} | {measured} | {goal} | {verdict} |")

    def at_least(v, goal):
        return None if v is None else v >= goal

    def at_most(v, goal):
        return None if v is None else v <= goal

    kernels = (("generated_c_kernel", "C"), ("generated_rust_kernel", "Rust"))
    best_ir = best_peer(lambda p: counts.get((p, "inverse"), (None,))[0])
    for row, label in kernels:
        ir = counts.get((row, "inverse"), (None,))[0]
        add(f"inverse, generated {label} kernel: instructions/eval (callgrind, libm included)",
            "—" if ir is None else f"{ir:,}", "<= 1,200", at_most(ir, 1200))
    for row, label, goal_note in (("generated_c_prepared", "C parameter-hoisted", ""),
                                  ("generated_c_prepared_v3", "C parameter-hoisted, -march=x86-64-v3", ""),
                                  ("generated_rust_dispatched", "Rust parameter-hoisted, CPU-dispatched", "")):
        ir = counts.get((row, "inverse"), (None,))[0]
        add(f"inverse, generated {label} kernel: instructions/eval (callgrind, libm included)",
            "—" if ir is None else f"{ir:,}", "<= 1,200", at_most(ir, 1200))
    v3_peer = counts.get(("casadi_structured_c_v3", "inverse"), (None,))[0]
    for row, label in (("generated_c_prepared_v3", "C parameter-hoisted, -march=x86-64-v3"),
                       ("generated_rust_dispatched", "Rust parameter-hoisted, CPU-dispatched")):
        ir = counts.get((row, "inverse"), (None,))[0]
        r = None if ir is None or v3_peer is None else v3_peer / ir
        add(f"inverse, generated {label} kernel: times fewer instructions than CasADi structured at "
            f"-march=x86-64-v3 ({'—' if v3_peer is None else f'{v3_peer:,}'})", x(r), ">= 3x", at_least(r, 3.0))
    for row, label in kernels:
        ir = counts.get((row, "inverse"), (None,))[0]
        peer_ir = None if best_ir is None else counts[(best_ir, "inverse")][0]
        r = None if ir is None or peer_ir is None else peer_ir / ir
        add(f"inverse, generated {label} kernel: times fewer instructions than the best CasADi "
            f"({PEER_LABEL.get(best_ir, '—')}, {'—' if peer_ir is None else f'{peer_ir:,}'})",
            x(r), ">= 3x", at_least(r, 3.0))
    for kernel, group in GROUPS:
        for row, label in kernels:
            v, best = inter_vs_best(inter, group, row)
            add(f"{kernel}, generated {label} kernel: speed-up vs the best CasADi "
                f"({PEER_LABEL.get(best, '—')}), interleaved", x(v), ">= 3x", at_least(v, 3.0))
    for kernel, group in GROUPS:
        vs = [inter.get((group, row), (None, None, None))[1] for row, _ in kernels]
        add(f"{kernel}: speed-up of the C / Rust kernel vs the reference, interleaved",
            " / ".join(x(v) for v in vs), "retired (the reference is the check, not the peer)", None)
    for peer in PEERS:
        pir = counts.get((peer, "inverse"), (None,))[0]
        pns = inter.get(("inverse_dynamics", peer), (None,))[0]
        pops = peer_ops(peer, "inverse")
        anchor = "~3,649 instructions (issue 16)" if peer == "casadi_structured_c" else "~2,474 / ~4,600 / ~370"
        add(f"CasADi {PEER_LABEL[peer]}, inverse: operations / instructions/eval / interleaved ns",
            f"{'—' if pops is None else f'{pops:,}'} / {'—' if pir is None else f'{pir:,}'} / {fmt_ns(pns)}",
            f"anchor {anchor}", None)
    ops = emit_ops(target, "inverse")
    add("inverse kernel operations after CSE", "—" if ops is None else f"{ops:,}", "<= 1,200", at_most(ops, 1200))
    # Issue 12: the linearization kernel (A, B) within 3x one forward-dynamics evaluation.
    lin_ops, fwd_ops = emit_ops(target, "linearize"), emit_ops(target, "forward")
    if lin_ops and fwd_ops:
        add("linearize (A, B) vs forward kernel: operations after CSE (issue 12)",
            f"{lin_ops:,} / {fwd_ops:,} = {x(lin_ops / fwd_ops)}", "<= 3x", at_most(lin_ops / fwd_ops, 3.0))
    for row, label in (("generated_c_kernel", "C"), ("generated_rust_kernel", "Rust")):
        lin, fwd = counts.get((row, "linearize"), (None,))[0], counts.get((row, "forward"), (None,))[0]
        if lin and fwd:
            add(f"linearize (A, B) vs forward, generated {label} kernel: instructions/eval (issue 12)",
                f"{lin:,} / {fwd:,} = {x(lin / fwd)}", "<= 3x", at_most(lin / fwd, 3.0))
    b_kernel = median_ns(target, "inverse_batch", "scalar_kernel/65536")
    for row, label, goal in (("rust_batch", "Rust batch API, 2 cores", 4.0),
                             ("rust_batch_1thread", "Rust batch API, one thread", 2.0),
                             # One thread by design (the caller owns the threads):
                             # the per-thread goal.
                             ("c_abi_batch", "C ABI batch (one thread)", 2.0)):
        b_row = median_ns(target, "inverse_batch", f"{row}/65536")
        b = None if b_kernel is None or b_row is None else b_kernel / b_row
        add(f"{label}, 65,536 states: rate vs the scalar kernel loop's", x(b), f">= {goal:.0f}x", at_least(b, goal))
    solve = {r[0]: r for r in tsv_rows(os.path.join(target, "solve", "throughput.tsv"))}
    for n in ("1000000", "100000"):
        ours, peer = solve.get(f"file-{n}"), solve.get(f"peer-file-{n}")
        if ours and peer:
            r = int(ours[3]) / int(peer[3]) if int(peer[3]) else None
            add(f"`rpsgen solve` vs the pandas + CasADi pipeline, {int(n):,}-row file: rows/s (ratio)",
                f"{int(ours[3]):,} vs {int(peer[3]):,} ({x(r)})", "ratio reported (no goal)", None)
            add(f"`rpsgen solve` vs the pandas + CasADi pipeline, {int(n):,}-row file: max RSS kB",
                f"{int(ours[4]):,} vs {int(peer[4]):,}", "reported (no goal)", None)
    if "file-1000000" in solve:
        rate = int(solve["file-1000000"][3])
        add("`rpsgen solve`, 1,000,000-row file: rows/s end to end", f"{rate:,}", ">= 1,000,000", rate >= 1_000_000)
    if "file-100000" in solve and "file-1000000" in solve:
        small, big = int(solve["file-100000"][4]), int(solve["file-1000000"][4])
        # 10x the rows: memory proportional to the rows would grow about 10x; allow 1.5x
        # for allocator and pipeline noise.
        add("`rpsgen solve` peak memory, 1e5 vs 1e6 rows (max RSS kB)", f"{small:,} vs {big:,}",
            "independent of rows (< 1.5x for 10x rows)", big < 1.5 * small)
    times = {r[0]: r for r in tsv_rows(os.path.join(target, "build_times.tsv"))}
    if "emit_c" in times:
        t = max(float(times["emit_c"][1]), float(times.get("emit_rust", times["emit_c"])[1]))
        add("emitting all kernels (`rpsgen emit`, slower of c and rust)", f"{t * 1000:.0f} ms", "< 0.5 s", t < 0.5)
    if "clean_release_build" in times:
        t, load = float(times["clean_release_build"][1]), times["clean_release_build"][2]
        add("release build of generated/ from clean", f"{t:.1f} s (load average {load})", "< 20 s", t < 20.0)
    print()
    print("Targets (issue 16; every CasADi comparison against its best formulation under that measure):")
    print()
    print("| target | measured | goal | |")
    print("|---|---:|---:|---|")
    for line in lines:
        print(line)


def tables(target):
    counts = instructions(target)
    inter = interleaved(target)
    results = [os.path.join(target, "interleaved.tsv"), os.path.join(target, "callgrind", "instructions.tsv"),
               os.path.join(target, "criterion", "inverse_dynamics", "reference", "new", "estimates.json"),
               os.path.join(target, "solve", "throughput.tsv")]
    stamps = [os.path.getmtime(p) for p in results if os.path.exists(p)]
    when = time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime(max(stamps) if stamps else time.time()))
    print(f"Measured {when} (last result written) on {machine()}; "
          f"load average (1 min) when the tables were written {os.getloadavg()[0]:.1f}.")
    print()
    print("Time per evaluation (speed-up = how many times faster than the reference / the best CasADi "
          "formulation, the fastest of the two under the same measure):")
    print()
    print("| group | row | criterion median ns | vs reference | vs best CasADi "
          "| interleaved median ns | vs reference | vs best CasADi |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    best_notes = []
    for kernel, group in GROUPS:
        ref = median_ns(target, group, "reference")
        c_best = best_peer(lambda p: median_ns(target, group, p))
        peer = None if c_best is None else median_ns(target, group, c_best)
        i_best = inter_best(inter, group)
        best_notes.append(f"{kernel}: criterion {PEER_LABEL.get(c_best, '—')}, interleaved {PEER_LABEL.get(i_best, '—')}")
        for row, label in ROWS:
            ns = median_ns(target, group, row)
            i_ns, i_ref, i_peers = inter.get((group, row), (None, None, {}))
            i_peer = None if i_best is None else i_peers.get(i_best)
            print(f"| {kernel} | {label} | {fmt_ns(ns)} | {ratio(ref, ns)} | {ratio(peer, ns)} "
                  f"| {fmt_ns(i_ns)} | {x(i_ref)} | {x(i_peer)} |")
    print()
    print("Best CasADi formulation: " + "; ".join(best_notes) + ".")
    print()
    print("Instructions per evaluation (callgrind; in parentheses the kernel's own code, the rest is libm's sin/cos/sincos):")
    print()
    print("| group | row | instructions/eval | / best CasADi's | / reference's |")
    print("|---|---|---:|---:|---:|")
    for kernel, group in GROUPS:
        best = best_peer(lambda p: counts.get((p, kernel), (None,))[0])
        peer_ir = None if best is None else counts[(best, kernel)][0]
        ref_ir = counts.get(("reference", kernel), (None, None))[0]
        for row, label in ROWS + IR_ROWS:
            ir = counts.get((row, kernel))
            if ir is None:
                ir_s = "—"
            elif ir[1] > 100:
                ir_s = f"{ir[0]:,} ({ir[1]:,})"
            else:
                ir_s = f"{ir[0]:,}"
            ir_peer = "—" if ir is None or peer_ir is None else f"{ir[0] / peer_ir:.2f}"
            ir_ref = "—" if ir is None or ref_ir is None else f"{ir[0] / ref_ir:.3f}"
            print(f"| {kernel} | {label} | {ir_s} | {ir_peer} | {ir_ref} |")
    batch_rows = [("scalar_kernel", "scalar loop, raw generated Rust kernel"),
                  ("scalar_api", "scalar loop, rps3_generated::inverse_dynamics"),
                  ("c_abi_batch", "C ABI rps3_inverse_dynamics_batch"),
                  ("rust_batch_1thread", "Rust batch API, one thread"),
                  ("rust_batch", "Rust batch API, rayon (Parallel::Auto)")]
    sizes = [1024, 65536]
    if any(median_ns(target, "inverse_batch", f"{r}/{n}") for r, _ in batch_rows for n in sizes):
        print()
        print("Batch inverse dynamics (criterion median per batch / batch size; speed-up over the scalar kernel loop):")
        print()
        print("| row | " + " | ".join(f"ns/state, n = {n:,} | speed-up" for n in sizes) + " |")
        print("|---|" + "---:|---:|" * len(sizes))
        for row, label in batch_rows:
            cells = []
            for n in sizes:
                t = median_ns(target, "inverse_batch", f"{row}/{n}")
                base = median_ns(target, "inverse_batch", f"scalar_kernel/{n}")
                cells.append(fmt_ns(None if t is None else t / n))
                cells.append(ratio(base, t))
            print(f"| {label} | " + " | ".join(cells) + " |")
    print()
    print("Operation counts after CSE:")
    print()
    peer_dir = os.environ.get("RPS3_PEER_DIR", os.path.join(ROOT, "target", "peer"))
    for what, path in (("rpsgen emit c --stats", os.path.join(target, "emit_stats.txt")),
                       ("bench/peer/generate.sh", os.path.join(peer_dir, "stats.txt"))):
        if os.path.exists(path):
            with open(path) as f:
                for line in f:
                    if line.strip():
                        print(f"    [{what}] {line.rstrip()}")
    times = os.path.join(target, "build_times.tsv")
    if os.path.exists(times):
        print()
        print("Generator costs (bench/build_times.sh):")
        print()
        with open(times) as f:
            for line in f:
                parts = line.rstrip("\n").split("\t")
                if parts[0].startswith("emit_"):
                    print(f"- `rpsgen emit {parts[0][5:]}`: {float(parts[1]) * 1000:.0f} ms (best of 5, process start included)")
                elif parts[0] == "clean_release_build":
                    print(f"- release build of generated/ (rps3-generated and its dependencies) from clean: "
                          f"{parts[1]} s (load average {parts[2]} when it started)")
    solve = os.path.join(target, "solve", "throughput.tsv")
    if os.path.exists(solve):
        print()
        print("`rpsgen solve` end to end, and on the same files in the same run the peer pipeline "
              "(`peer-`: bench/peer/solve_peer.py, pandas read_csv + the structured CasADi inverse "
              "mapped over the rows + to_csv) (/usr/bin/time -v; output CSV written to a file):")
        print()
        print("| input | rows | wall s | rows/s | max RSS kB |")
        print("|---|---:|---:|---:|---:|")
        with open(solve) as f:
            for line in f:
                name, rows, wall, rate, rss = line.rstrip("\n").split("\t")
                print(f"| {name} | {int(rows):,} | {wall} | {int(rate):,} | {int(rss):,} |")

    targets(target)

if __name__ == "__main__":
    main()
