//! The plan on screen: the last feasible plan, the scene it was made from, and its snapshots at
//! the current time, computed once a frame instead of once per use (a swarm's snapshot costs
//! milliseconds).

use std::cell::RefCell;
use std::rc::Rc;

use crate::scene::Scene;
use crate::sim::snapshot::{Snapshot, SpacecraftState, SparseSnapshot};
use crate::viewer::planner::Planned;

/// The snapshots of the last times asked for.
#[derive(Default)]
struct SnapshotCache {
    /// (plan generation, t) and the snapshot there.
    snap: Option<(u64, f64, Rc<Snapshot>)>,
    /// A swarm's sparse snapshot: (plan generation, t, selected) and the snapshot there.
    sparse: Option<(u64, f64, Option<usize>, Rc<SparseSnapshot>)>,
    /// Its snapshot part (the detailed spacecraft's states) on its own.
    light: Option<(u64, f64, Rc<Snapshot>)>,
}

/// The plan shown.
pub(crate) struct Shown {
    pub planned: Planned,
    /// The scene `planned` was made from.
    pub scene: Scene,
    /// Counts the plans shown (keys the caches).
    pub generation: u64,
    cache: RefCell<SnapshotCache>,
}

impl Shown {
    pub fn new(planned: Planned, scene: Scene) -> Self {
        Self {
            planned,
            scene,
            generation: 0,
            cache: RefCell::default(),
        }
    }

    /// Shows a new plan, made from `scene`.
    pub fn replace(&mut self, planned: Planned, scene: Scene) {
        self.planned = planned;
        self.scene = scene;
        self.generation += 1;
    }

    pub fn duration(&self) -> f64 {
        self.planned.statics.duration
    }

    /// A swarm's sparse snapshot at `t` (statics of a point cloud only): its detailed
    /// spacecraft, the fuel table's rows and the `selected` one, in index order.
    pub fn sparse(&self, t: f64, selected: Option<usize>) -> Option<Rc<SparseSnapshot>> {
        let cs = self.planned.statics.cloud.as_ref()?;
        let mut c = self.cache.borrow_mut();
        if let Some((g, at, sel, s)) = &c.sparse
            && *g == self.generation
            && at.to_bits() == t.to_bits()
            && *sel == selected
        {
            return Some(s.clone());
        }
        let mut which = cs.detail.clone();
        which.extend(self.planned.table_rows.iter().copied().chain(selected));
        which.sort_unstable();
        which.dedup();
        let s = Rc::new(self.planned.timeline.sparse_snapshot(t, &which));
        c.sparse = Some((self.generation, t, selected, s.clone()));
        Some(s)
    }

    /// The state of spacecraft `i` at `t` (of a swarm: if it is one the sparse snapshot holds).
    pub fn state(&self, t: f64, selected: Option<usize>, i: usize) -> Option<SpacecraftState> {
        match self.sparse(t, selected) {
            Some(sp) => sp
                .which
                .binary_search(&i)
                .ok()
                .and_then(|k| sp.snapshot.spacecraft.get(k).cloned()),
            None => self.snapshot(t).spacecraft.get(i).cloned(),
        }
    }

    /// Fuel left in spacecraft `i`'s tank at `t` (kg).
    pub fn fuel_now(&self, t: f64, selected: Option<usize>, i: usize) -> f64 {
        match self.sparse(t, selected) {
            Some(sp) => sp.fuel.get(i).copied().unwrap_or(f64::NAN),
            None => self
                .snapshot(t)
                .spacecraft
                .get(i)
                .map_or(f64::NAN, |s| s.fuel),
        }
    }

    /// The snapshot's time, rotation, phase and campaign at `t`, without a swarm's 10^6 states.
    pub fn now(&self, t: f64, selected: Option<usize>) -> Rc<Snapshot> {
        let Some(sp) = self.sparse(t, selected) else {
            return self.snapshot(t);
        };
        let mut c = self.cache.borrow_mut();
        if let Some((g, at, s)) = &c.light
            && *g == self.generation
            && at.to_bits() == t.to_bits()
        {
            return s.clone();
        }
        let s = Rc::new(sp.snapshot.clone());
        c.light = Some((self.generation, t, s.clone()));
        s
    }

    /// The whole snapshot at `t`.
    pub fn snapshot(&self, t: f64) -> Rc<Snapshot> {
        let mut c = self.cache.borrow_mut();
        if let Some((g, at, s)) = &c.snap
            && *g == self.generation
            && at.to_bits() == t.to_bits()
        {
            return s.clone();
        }
        let s = Rc::new(self.planned.timeline.snapshot(t));
        c.snap = Some((self.generation, t, s.clone()));
        s
    }

    /// The rotation under way at `t`.
    pub fn rotation_now(&self, t: f64, selected: Option<usize>) -> usize {
        let n = self.planned.plan.rotations.len();
        self.now(t, selected)
            .rotation_index
            .min(n.saturating_sub(1))
    }

    /// The name of spacecraft `i`.
    pub fn name_of(&self, i: usize) -> &str {
        self.planned
            .plan
            .spacecraft
            .get(i)
            .map_or("", |s| s.name.as_str())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::viewer::planner::plan_scene;

    /// The default scene, planned and shown.
    pub(crate) fn default_shown() -> Shown {
        let scene = Scene::parse(crate::scene::DEFAULT_SCENE, "default.toml").unwrap();
        let planned = plan_scene(&scene, false, None).unwrap();
        Shown::new(planned, scene)
    }

    #[test]
    fn a_snapshot_is_computed_once_per_time_and_plan() {
        let mut s = default_shown();
        let a = s.snapshot(10.0);
        assert!(Rc::ptr_eq(&a, &s.snapshot(10.0)));
        assert!(!Rc::ptr_eq(&a, &s.snapshot(11.0)));
        let b = s.snapshot(10.0);
        let again = plan_scene(&s.scene, false, None).unwrap();
        let scene = s.scene.clone();
        s.replace(again, scene);
        assert!(!Rc::ptr_eq(&b, &s.snapshot(10.0)));
        // Not a swarm: no sparse snapshot, and `now` is the whole one.
        assert!(s.sparse(10.0, None).is_none());
        assert!(Rc::ptr_eq(&s.now(10.0, None), &s.snapshot(10.0)));
        assert_eq!(s.fuel_now(0.0, None, 0), s.planned.plan.spacecraft[0].fuel);
        assert_eq!(s.name_of(99), "");
    }
}
