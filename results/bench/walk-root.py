#!/usr/bin/env python3
"""The root's static bounds of an instance without stationary tasks or poses
(standard-library Python; an illustration of the exact crate's walk module,
not its code): the per-move bound P(first + ret - arr) + arr H + sum_m (a_m -
arr) L_m over all tasks (a_m the sorted cheapest ways into tasks, no split
classes, no split caps), and the walk bound P B_1 + r_min (H - P) + sum_t (r_t
- r_min) L_t from home, B_d the least walk through at least d tasks (no
return to the task before last) and home.

  results/bench/walk-root.py INSTANCE.json
"""
import json, sys, heapq
inst=json.load(open(sys.argv[1]))
tasks=inst['tasks']; D=inst['durations']; N=len(tasks); INF=float('inf')
p=sorted((f['probability'] for f in inst['faults']), reverse=True); K=len(p); P=sum(p)
T=list(range(1,N+1))
# A0: shortest path to home over tasks (Dijkstra on complete graph)
A0={t:D[t][0] for t in T}
changed=True
while changed:
    changed=False
    for t in T:
        for u in T:
            if u!=t and D[t][u]+A0[u] < A0[t]-1e-15: A0[t]=D[t][u]+A0[u]; changed=True
B=[{t:[(A0[t],-1),(A0[t],-2)] for t in T}]
DM=K
for d in range(1,DM):
    prev=B[-1]; cur={}
    for t in T:
        b1=(INF,-1); b2=(INF,-1)
        for u in T:
            if u==t: continue
            x1,x2=prev[u]
            v=D[t][u]+(x1[0] if x1[1]!=t else x2[0])
            if v<b1[0]: b2=b1; b1=(v,u)
            elif v<b2[0]: b2=(v,u)
        cur[t]=[b1,b2]
    B.append(cur)
def R0(d): return min(D[0][t]+B[d-1][t][0][0] for t in T)
R=[None]+[R0(d) for d in range(1,DM+1)]
r=[R[m+1]-R[m] for m in range(1,DM)]
assert all(x>=-1e-12 for x in r), min(r)
rmin=min(r)
h=list(p); heapq.heapify(h); H=0
while len(h)>1:
    a=heapq.heappop(h); b=heapq.heappop(h); H+=a+b; heapq.heappush(h,a+b)
def L(m): return sum(p[2**m:]) if 2**m<K else 0.0
newb=P*R[1]+rmin*(H-P)+sum((r[m-1]-rmin)*L(m) for m in range(1,DM))
e=[0]+[min(D[j][i] for j in T if j!=i) for i in T]; es=sorted(e[1:])
first=min(D[0][t] for t in T); ret=min(D[t][0] for t in T); arr=es[0]
oldb=P*(first+ret-arr)+arr*H+sum((es[m-1]-arr)*L(m) for m in range(2,len(es)+1))
print(f"K {K} H {H:.3f} rmin {rmin:.3f} R1 {R[1]:.3f} first increments {[round(x,3) for x in r[:10]]}")
print(f"old static root {oldb:.4f}  new walk root {newb:.4f}")
