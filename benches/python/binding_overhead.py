"""The Python binding's cost: `contact-rrt plan --json` and `contact_rrt.Scene.plan()` on the
same seeds, interleaved, medians (run from the repository root, in the venv that
scripts/test-python.sh makes): python benches/python/binding_overhead.py SCENE N"""
import contact_rrt, json, subprocess, time, statistics as st, sys
scene_path = sys.argv[1]; seeds = range(int(sys.argv[2]))
sc = contact_rrt.Scene(scene_path)
cli_total, py_wall, py_total, cli_wall = [], [], [], []
for s in seeds:
    t = time.perf_counter(); r = subprocess.run(["target/release/contact-rrt", "plan", scene_path, "--seed", str(s), "--json", "--threads", "2"], capture_output=True, text=True); cli_wall.append(time.perf_counter() - t)
    cli_total.append(json.loads(r.stdout)["timings"]["total_s"])
    t = time.perf_counter(); p = sc.plan(seed=s, threads=2); py_wall.append(time.perf_counter() - t)
    py_total.append(p.timings["total_s"])
m = lambda v: st.median(v) * 1000
print(f"{scene_path}: {len(seeds)} seeds, medians: CLI plan total_s {m(cli_total):.2f} ms; Python plan() wall {m(py_wall):.2f} ms, its total_s {m(py_total):.2f} ms; wall/total_s in Python {st.median(py_wall)/st.median(py_total):.3f}; Python wall / CLI total_s {st.median(py_wall)/st.median(cli_total):.3f}")
