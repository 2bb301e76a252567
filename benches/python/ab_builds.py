"""Two builds side by side, one run: `bench --trials 10 --method underactuated --threads 2 --json` on the four default scenes (or the SCENE files given, repository paths), seeds 0-19, each build on its own checkout's scene files, interleaved; prints success, median plan time and mean tip error, and whether the plans are the same. Arguments: OLD_BIN OLD_CHECKOUT NEW_BIN NEW_CHECKOUT [SCENE...]."""
import os, sys
OLD_BIN, OLD_ROOT, NEW_BIN, NEW_ROOT = sys.argv[1:5]
import json, subprocess, statistics as st
scenes=sys.argv[5:] or [f"models/{s}.xml" for s in ["pendulum_shelf","ur5_paper_shelf","gantry_pendulum_3d","ur5_paper_shelf_3d"]]
rows=[]
for rep in range(2):
  for sc in scenes:
    for name,binp,root in [("old",OLD_BIN, OLD_ROOT),("new",NEW_BIN, NEW_ROOT)]:
        r=subprocess.run([binp,"bench",f"{root}/{sc}","--trials","10","--seed",str(10*rep),"--method","underactuated","--threads","2","--json"],capture_output=True,text=True,cwd=root)
        j=json.loads(r.stdout); j=j[0] if isinstance(j,list) else j
        ts=[t for t in j["trials"]]
        rows.append((sc,name,rep,ts))
out={}
for sc,name,rep,ts in rows:
    d=out.setdefault((sc,name),[]); d.extend(ts)
print("| scene | build | success | median plan time (ms) | mean tip error (mm) |")
print("|---|---|---|---|---|")
for sc in scenes:
  for name in ["old","new"]:
    ts=out[(sc,name)]
    succ=sum(t["success"] for t in ts); med=st.median(t["time_s"] for t in ts)*1000
    tips=[t["tip_error_m"] for t in ts if t["tip_error_m"] is not None]
    print(f"| {sc} | {name} | {succ}/{len(ts)} | {med:.1f} | {(1000*st.mean(tips)) if tips else float('nan'):.2f} |")
# identical plans?
for sc in scenes:
    a=out[(sc,"old")]; b=out[(sc,"new")]
    same=all(x["success"]==y["success"] and x["tip_error_m"]==y["tip_error_m"] and x["rollouts"]==y["rollouts"] for x,y in zip(a,b))
    print(sc,"plans identical (success, tip error, rollouts):",same)
