//! The zone bound ([`crate::Switches::zone_bound`], on): the changeovers a
//! fault's path cannot avoid.
//!
//! The move bound of the `bounds` module prices every move after a path's
//! first task at e(o), the cheapest move into task o from another
//! splitting robotic task. On a robot cell with several instruments the
//! cheapest move into a probe comes from a probe of the same instrument,
//! so e(o) holds no changeover, while a fault whose probes need two
//! instruments pays at least one. This module finds such structure in the
//! duration matrix alone and charges for it.
//!
//! Zones. Any partition of the robotic tasks into zones gives a valid
//! bound (below); a good one groups tasks that are cheap to move between.
//! With x(a, b) = cost(pos(a), b) - min_o cost(pos(o), b) (how much dearer
//! entering b from a is than from b's cheapest predecessor) and d(a, b) =
//! max(x(a, b), x(b, a)), the zones are the single-linkage clusters of d:
//! the components left when the z - 1 largest edges of d's minimum
//! spanning tree are cut, for the z in 2..=[`MAX_ZONES`] that gives the
//! largest bound at the root (none if no z gives a positive one). On the
//! generator's instances they are its instruments (a changeover costs 2 s,
//! moves within one instrument's probes well under 1 s).
//!
//! The bound. In a state F, for a robotic splitting task o of zone Z(o),
//! let e(o) be its entry as in the `cover` module (the cheapest move into
//! o from a splitting robotic task of another class) and e_x(o) >= e(o)
//! the cheapest such move from another zone; s(o) = e_x(o) - e(o) and,
//! per zone Z, sigma_Z = min s(o) over Z's splitting tasks (0 when none
//! can be entered from another zone). The cover floor of a robotic
//! candidate i charges every move of a path below i at least the entry e
//! of the task it enters (the child's first move from pos(i) included);
//! a stationary task leaves the robot where it was. So along fault k's
//! path below i, whose robotic tasks lie in the zone set V, every zone of
//! V other than Z(i) is entered from another zone at least once, at a cost
//! of at least e + sigma: the path costs at least the floor's charge plus
//! g_i(V) = sum over V less Z(i) of sigma_Z.
//!
//! V is not known, but it tells k apart: for every other fault k' of k's
//! side F' of i, the path holds a task telling k and k' apart (as in the
//! `cover` module), and that task is stationary or of a zone in V. So with
//! T_k = min g_i(C) over the zone sets C whose tasks (with the stationary
//! ones) tell k apart from every other fault of F' (the minimum runs over
//! every such C, V among them), sum over F' of p_k T_k adds to the floor.
//! The tasks below i split F, and sigma from F's tasks serves every path
//! below it. At the root (for choosing the zones) the path starts from
//! home, in no zone: g(C) = sum sigma - max sigma over C (the first zone
//! entered may be the dearest).
//!
//! Where it acts: with the cover floors only (the top states once the
//! root is searched again, instances of at least 64 faults and at most 64
//! tasks: the `cover` module), so a proof that ends in the first search
//! never pays for it (counted in `zone_raises`: candidates whose floor
//! the zone terms raised). Measured on the ten seed-1 25x40 multi-fault
//! instances (m = 2): see `results/bench/exact-multifault-25x40.txt`.
//! Tried and left: the terms on every set of 16 faults or more, in the
//! move bound's child bounds (session 7, not kept): a sparse 25x40 proof
//! expands 36 % fewer states but takes 1.12x the CPU.

use crate::bits::Bits;
use crate::bounds::{Renumbered, StateInfo};

/// At most this many zones.
pub(crate) const MAX_ZONES: usize = 4;

/// The zone of each robotic task.
#[derive(Debug, Clone)]
pub(crate) struct Zones {
    /// Per task: its zone, [`NO_ZONE`] for a stationary task.
    pub of_task: Vec<u8>,
}

/// A stationary task's zone.
pub(crate) const NO_ZONE: u8 = u8::MAX;

/// A set's zone quantities, shared by its candidates' sides (buffers
/// reused across sets).
#[derive(Default)]
pub(crate) struct ZoneState<const W: usize> {
    sigma: [f64; MAX_ZONES],
    /// The zones holding a splitting robotic task (bits); 0 when the set
    /// gets no zone terms.
    present: u8,
    /// The zone sets tried, each a bit set over zones (`present` itself
    /// excluded: it tells every pair apart).
    subsets: Vec<u8>,
    /// The index in `subsets` of each single zone (u8::MAX: none), and of
    /// the empty set (stationary tasks alone), if tried.
    single: [u8; MAX_ZONES],
    /// The set prepared, its splitting tasks per zone (`nw` words each)
    /// and its stationary splitting tasks.
    set: Option<Bits<W>>,
    zone_tasks: Vec<u64>,
    stat_tasks: Vec<u64>,
    /// Which tried zone sets have their groups yet (bits).
    grouped: u32,
    /// Per tried zone set c: each fault's group (the faults of the set
    /// alike on the tasks of c and the stationary ones), at `c * k + fault`.
    group: Vec<Bits<W>>,
    /// Per tried zone set: the faults it tells apart from the rest of the
    /// set (their group is themselves alone).
    told: Vec<Bits<W>>,
    /// Scratch: the tasks of a zone set, sort keys.
    task_mask: Vec<u64>,
    keys: Vec<(u64, u32)>,
    wide_keys: Vec<u64>,
    order: Vec<u32>,
    idx: Vec<u32>,
}

impl<const W: usize> ZoneState<W> {
    /// Whether the set gets zone terms (two zones or more, and a zone
    /// change that costs something).
    pub fn active(&self) -> bool {
        self.present.count_ones() >= 2
    }
}

impl<const W: usize> Renumbered<W> {
    /// Derives the zones (module docs) when the instance has enough faults
    /// and tasks, else leaves none.
    pub(crate) fn derive_zones(&mut self) {
        self.zones = None;
        let robotic: Vec<usize> = (0..self.n)
            .filter(|&i| self.robotic_pos(i).is_some())
            .collect();
        if robotic.len() < 4 {
            return;
        }
        let best_in: Vec<f64> = (0..self.n)
            .map(|i| match self.robotic_pos(i) {
                None => 0.0,
                Some(_) => robotic
                    .iter()
                    .filter(|&&o| o != i)
                    .map(|&o| self.cost(self.pos_of_task(o), i))
                    .fold(f64::INFINITY, f64::min),
            })
            .collect();
        let x = |a: usize, b: usize| self.cost(self.pos_of_task(a), b) - best_in[b];
        let d = |a: usize, b: usize| x(a, b).max(x(b, a));
        // Prim's minimum spanning tree over the robotic tasks.
        let r = robotic.len();
        let mut in_tree = vec![false; r];
        let mut dist = vec![f64::INFINITY; r];
        let mut from = vec![usize::MAX; r];
        let mut edges: Vec<(f64, usize, usize)> = Vec::with_capacity(r);
        dist[0] = 0.0;
        for _ in 0..r {
            let Some(u) = (0..r)
                .filter(|&u| !in_tree[u])
                .min_by(|&a, &b| dist[a].total_cmp(&dist[b]).then(a.cmp(&b)))
            else {
                break;
            };
            in_tree[u] = true;
            if from[u] != usize::MAX {
                edges.push((dist[u], from[u], u));
            }
            for v in 0..r {
                if !in_tree[v] {
                    let w = d(robotic[u], robotic[v]);
                    if w < dist[v] {
                        dist[v] = w;
                        from[v] = u;
                    }
                }
            }
        }
        // Largest edges first (ties by position: deterministic).
        edges.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let all = Bits::<W>::full(self.p.len());
        let sw = crate::Switches::default();
        let mut best: Option<(f64, Zones)> = None;
        for z in 2..=MAX_ZONES.min(r) {
            // Union-find over the tree's edges but the z - 1 largest.
            let mut parent: Vec<usize> = (0..r).collect();
            fn find(p: &mut [usize], mut a: usize) -> usize {
                while p[a] != a {
                    p[a] = p[p[a]];
                    a = p[a];
                }
                a
            }
            for &(_, a, b) in edges.iter().skip(z - 1) {
                let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
                parent[ra.max(rb)] = ra.min(rb);
            }
            let mut label = vec![usize::MAX; r];
            let mut count = 0;
            let mut of_task = vec![NO_ZONE; self.n];
            for u in 0..r {
                let root = find(&mut parent, u);
                if label[root] == usize::MAX {
                    label[root] = count;
                    count += 1;
                }
                of_task[robotic[u]] = label[root] as u8;
            }
            let zones = Zones { of_task };
            self.zones = Some(zones.clone());
            let info = self.state_info(&all, &sw);
            let mut zs = ZoneState::<W>::default();
            self.prepare_zones(&all, &info, &mut zs);
            let term = self.zone_term(&all, None, &mut zs);
            if term > best.as_ref().map_or(1e-9, |b| b.0) {
                best = Some((term, zones));
            }
        }
        self.zones = best.map(|b| b.1);
    }

    /// The zone quantities of `set` (its `info` filled) into `zs`; the
    /// groups of the single zones (the rest on demand).
    pub(crate) fn prepare_zones(&self, set: &Bits<W>, info: &StateInfo, zs: &mut ZoneState<W>) {
        zs.present = 0;
        zs.subsets.clear();
        let Some(zones) = &self.zones else {
            return;
        };
        let mask = &info.split_mask;
        let in_mask = |o: usize| (mask[o / 64] >> (o % 64)) & 1 == 1;
        let nw = self.nw;
        zs.sigma = [f64::INFINITY; MAX_ZONES];
        zs.zone_tasks.clear();
        zs.zone_tasks.resize(MAX_ZONES * nw, 0);
        zs.stat_tasks.clear();
        zs.stat_tasks.resize(nw, 0);
        let mut present = 0u8;
        for &i in &info.split_tasks {
            let zi = zones.of_task[i];
            if zi == NO_ZONE {
                zs.stat_tasks[i / 64] |= 1 << (i % 64);
                continue;
            }
            present |= 1 << zi;
            zs.zone_tasks[zi as usize * nw + i / 64] |= 1 << (i % 64);
            // e(i) and e_x(i): the first splitting predecessors in cost
            // order, any zone and another zone.
            let mut e = None;
            for &o in self.in_sorted_of(i) {
                let o = o as usize;
                if !in_mask(o) {
                    continue;
                }
                let c = self.cost(self.pos_of_task(o), i);
                let e = *e.get_or_insert(c);
                if zones.of_task[o] != zi {
                    let s = &mut zs.sigma[zi as usize];
                    *s = s.min((c - e).max(0.0));
                    break;
                }
            }
        }
        for s in zs.sigma.iter_mut() {
            if !s.is_finite() {
                *s = 0.0;
            }
        }
        let sum: f64 = (0..MAX_ZONES)
            .filter(|&z| present >> z & 1 == 1)
            .map(|z| zs.sigma[z])
            .sum();
        if present.count_ones() < 2 || sum <= 0.0 {
            return;
        }
        zs.present = present;
        // Every proper subset of the present zones (the empty one only
        // with stationary splitting tasks).
        let has_stationary = zs.stat_tasks.iter().any(|&w| w != 0);
        let mut c = present;
        loop {
            c = c.wrapping_sub(1) & present;
            if c == present {
                break;
            }
            if c != 0 || has_stationary {
                zs.subsets.push(c);
            }
            if c == 0 {
                break;
            }
        }
        zs.single = [u8::MAX; MAX_ZONES];
        for (ci, &c) in zs.subsets.iter().enumerate() {
            if c.is_power_of_two() {
                zs.single[c.trailing_zeros() as usize] = ci as u8;
            }
        }
        let k = self.p.len();
        zs.set = Some(*set);
        zs.grouped = 0;
        zs.group.clear();
        zs.group.resize(zs.subsets.len() * k, Bits::EMPTY);
        zs.told.clear();
        zs.told.resize(zs.subsets.len(), Bits::EMPTY);
        for z in 0..MAX_ZONES {
            if zs.single[z] != u8::MAX {
                self.group_zone_set(zs, zs.single[z] as usize);
            }
        }
    }

    /// The groups (and the faults told apart) of tried zone set `ci`.
    fn group_zone_set(&self, zs: &mut ZoneState<W>, ci: usize) {
        let nw = self.nw;
        let k = self.p.len();
        let c = zs.subsets[ci];
        zs.task_mask.clear();
        zs.task_mask.extend_from_slice(&zs.stat_tasks);
        for z in 0..MAX_ZONES {
            if c >> z & 1 == 1 {
                for w in 0..nw {
                    zs.task_mask[w] |= zs.zone_tasks[z * nw + w];
                }
            }
        }
        // The members in key order; each run of equal keys is a group.
        let Some(set) = zs.set else {
            return;
        };
        zs.order.clear();
        zs.wide_keys.clear();
        zs.keys.clear();
        if nw == 1 {
            let m = zs.task_mask[0];
            set.for_each(|f| zs.keys.push((self.sig[f] & m, f as u32)));
            zs.keys.sort_unstable();
            zs.wide_keys.extend(zs.keys.iter().map(|x| x.0));
            zs.order.extend(zs.keys.iter().map(|x| x.1));
        } else {
            let mut raw = Vec::with_capacity(set.len() as usize * nw);
            set.for_each(|f| {
                zs.keys.push((0, f as u32));
                for w in 0..nw {
                    raw.push(self.sig[f * nw + w] & zs.task_mask[w]);
                }
            });
            zs.idx.clear();
            zs.idx.extend(0..zs.keys.len() as u32);
            let key = |x: u32| &raw[x as usize * nw..(x as usize + 1) * nw];
            zs.idx.sort_unstable_by(|&a, &b| key(a).cmp(key(b)));
            for &x in &zs.idx {
                zs.wide_keys.extend_from_slice(key(x));
                zs.order.push(zs.keys[x as usize].1);
            }
        }
        let groups = &mut zs.group[ci * k..(ci + 1) * k];
        let wk = &zs.wide_keys;
        let same = |a: usize, b: usize| match nw {
            1 => wk[a] == wk[b],
            _ => wk[a * nw..(a + 1) * nw] == wk[b * nw..(b + 1) * nw],
        };
        let m = zs.order.len();
        let mut x = 0;
        while x < m {
            let mut y = x + 1;
            while y < m && same(x, y) {
                y += 1;
            }
            let mut g = Bits::<W>::EMPTY;
            for &f in &zs.order[x..y] {
                g.insert(f as usize);
            }
            for &f in &zs.order[x..y] {
                groups[f as usize] = g;
            }
            if y == x + 1 {
                zs.told[ci].insert(zs.order[x] as usize);
            }
            x = y;
        }
        zs.grouped |= 1 << ci;
    }

    /// sum over the faults of `side` of p_k T_k (module docs) below the
    /// robotic candidate `i` of the set `zs` was prepared for (`None`: the
    /// set itself, from home).
    pub(crate) fn zone_term(&self, side: &Bits<W>, i: Option<usize>, zs: &mut ZoneState<W>) -> f64 {
        let Some(zones) = &self.zones else {
            return 0.0;
        };
        let zi = i.map_or(NO_ZONE, |i| zones.of_task[i]);
        if !zs.active() || (i.is_some() && zi == NO_ZONE) {
            return 0.0;
        }
        let sigma = zs.sigma;
        let g = move |c: u8| -> f64 {
            let (mut sum, mut max) = (0.0, 0.0f64);
            for (z, &s) in sigma.iter().enumerate() {
                if c >> z & 1 == 1 && z != zi as usize {
                    sum += s;
                    max = max.max(s);
                }
            }
            // From home (no zone): the first zone entered may be the dearest.
            if zi == NO_ZONE {
                sum - max
            } else {
                sum
            }
        };
        let full = g(zs.present);
        if full <= 0.0 {
            return 0.0;
        }
        // A zone set holding i's zone tells k apart in the side iff it does
        // in the set (the side's faults agree on i): the faults i's zone
        // alone tells apart cost nothing.
        let open = match (zi != NO_ZONE).then(|| zs.single[zi as usize]) {
            Some(ci) if ci != u8::MAX => side.and_not(&zs.told[ci as usize]),
            _ => *side,
        };
        if open == Bits::EMPTY {
            return 0.0;
        }
        let all = (1u32 << zs.subsets.len()) - 1;
        if zs.grouped != all {
            for ci in 0..zs.subsets.len() {
                if zs.grouped >> ci & 1 == 0 {
                    self.group_zone_set(zs, ci);
                }
            }
        }
        let mut order = [(0.0, 0u8, false); 1 << MAX_ZONES];
        let mut m = 0;
        for (ci, &c) in zs.subsets.iter().enumerate() {
            let v = g(c);
            if v < full {
                order[m] = (v, ci as u8, zi != NO_ZONE && c >> zi & 1 == 1);
                m += 1;
            }
        }
        let order = &mut order[..m];
        order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let k = self.p.len();
        let mut total = 0.0;
        open.for_each(|f| {
            let t = order
                .iter()
                .find(|&&(_, ci, holds)| match holds {
                    true => zs.told[ci as usize].contains(f),
                    false => zs.group[ci as usize * k + f].and(side).is_single(),
                })
                .map_or(full, |x| x.0);
            total += self.p[f] * t;
        });
        total
    }
}

#[cfg(test)]
#[path = "zones_tests.rs"]
mod tests;
