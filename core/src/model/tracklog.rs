//! The leader's track log Q_LOG (sec. 3.3) and the search for the current
//! attraction point (CAP): clearance (eq. 3.5), Version I (Algorithm 1) and
//! Version II (Algorithm 4).

use alloc::collections::VecDeque;
use glam::DVec2;

use crate::base::math;

/// Where a follower is attracted to: the leader itself, or a logged sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Cap {
    /// The leader's current position (Q_LOG's head).
    Leader,
    /// The sample with this absolute sequence number. Samples are tracked by
    /// number, not index, because the head moves every time a sample is added.
    Sample(u64),
}

impl Cap {
    /// Whether this is the leader itself (the robot is not following the log).
    #[must_use]
    pub fn is_leader(self) -> bool {
        self == Self::Leader
    }
}

/// The last `capacity` leader positions, one every `spacing` metres travelled, newest first.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrackLog {
    samples: VecDeque<(u64, DVec2)>,
    capacity: usize,
    spacing: f64,
    next_seq: u64,
}

/// Clearance (eq. 3.5): from `q` towards `p`, with repulsion `f_rep`, the
/// direction is clear when `F̂_rep · (p − q)/|p − q| > ξ_max`. No repulsion, clear.
#[must_use]
pub fn has_clearance(q: DVec2, f_rep: DVec2, p: DVec2, xi_max: f64) -> bool {
    let f_len = math::length(f_rep);
    let to_p = p - q;
    let d = math::length(to_p);
    if f_len == 0.0 || d == 0.0 || !f_len.is_finite() {
        return true;
    }
    (f_rep / f_len).dot(to_p / d) > xi_max
}

impl TrackLog {
    /// An empty log of `capacity` samples, one per `spacing` metres.
    #[must_use]
    pub fn new(capacity: usize, spacing: f64) -> Self {
        Self {
            samples: VecDeque::with_capacity(capacity),
            capacity: capacity.max(1),
            spacing,
            next_seq: 0,
        }
    }

    /// Whether this log, read from a snapshot, is one `fresh` (built for
    /// the same parameters) could have become: the same capacity and
    /// spacing, no more samples than fit, numbered one after another
    /// newest first (the attraction points find samples by those numbers).
    #[must_use]
    pub fn fits(&self, fresh: &Self) -> bool {
        self.capacity == fresh.capacity
            && self.spacing.to_bits() == fresh.spacing.to_bits()
            && self.samples.len() <= self.capacity
            && self
                .samples
                .iter()
                .enumerate()
                .all(|(k, &(seq, _))| seq.checked_add(k as u64 + 1) == Some(self.next_seq))
    }

    /// Changes capacity and spacing, keeping the newest samples that fit.
    pub fn reconfigure(&mut self, capacity: usize, spacing: f64) {
        self.capacity = capacity.max(1);
        self.spacing = spacing;
        self.samples.truncate(self.capacity);
    }

    /// Logs the leader at `p` if it moved at least the spacing since the last sample.
    pub fn record(&mut self, p: DVec2) {
        let far = self
            .samples
            .front()
            .is_none_or(|&(_, last)| math::length(p - last) >= self.spacing);
        if far {
            if self.samples.len() == self.capacity {
                self.samples.pop_back();
            }
            self.samples.push_front((self.next_seq, p));
            self.next_seq = self.next_seq.saturating_add(1);
        }
    }

    /// Samples, newest first, with their sequence numbers.
    pub fn samples(&self) -> impl Iterator<Item = (u64, DVec2)> + '_ {
        self.samples.iter().copied()
    }

    /// Number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether no sample was logged yet.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The log as the thesis indexes it: 0 is the leader now, k ≥ 1 the k-th newest sample.
    fn point(&self, k: usize, leader: DVec2) -> DVec2 {
        if k == 0 {
            leader
        } else {
            self.samples[k - 1].1
        }
    }

    fn cap_at(&self, k: usize) -> Cap {
        if k == 0 {
            Cap::Leader
        } else {
            Cap::Sample(self.samples[k - 1].0)
        }
    }

    /// Index of a CAP now; a sample that fell off the log maps to the oldest one.
    fn index_of(&self, cap: Cap) -> usize {
        match cap {
            Cap::Leader => 0,
            Cap::Sample(seq) => match self.samples.front() {
                None => 0,
                Some(&(newest, _)) => {
                    let back = newest.saturating_sub(seq);
                    usize::try_from(back)
                        .map_or(self.samples.len(), |b| (b + 1).min(self.samples.len()))
                }
            },
        }
    }

    /// Position of a CAP.
    #[must_use]
    pub fn position(&self, cap: Cap, leader: DVec2) -> DVec2 {
        self.point(self.index_of(cap), leader)
    }

    /// Version I (Algorithm 1): the first point, from the leader back in time,
    /// with clearance; none clear keeps the oldest point.
    #[must_use]
    pub fn search_v1(&self, q: DVec2, f_rep: DVec2, leader: DVec2, xi_max: f64) -> Cap {
        for k in 0..=self.samples.len() {
            if has_clearance(q, f_rep, self.point(k, leader), xi_max) {
                return self.cap_at(k);
            }
        }
        self.cap_at(self.samples.len())
    }

    /// Version II (Algorithm 4): from the last CAP roll towards the leader while
    /// clearance(ξ_max1) holds, then back towards older points until
    /// clearance(ξ_max2) holds. If no point qualifies the last CAP stays.
    #[must_use]
    pub fn search_v2(
        &self,
        q: DVec2,
        f_rep: DVec2,
        leader: DVec2,
        last: Cap,
        xi_max1: f64,
        xi_max2: f64,
    ) -> Cap {
        let mut k = self.index_of(last);
        while k > 0 {
            if !has_clearance(q, f_rep, self.point(k, leader), xi_max1) {
                break;
            }
            k -= 1;
        }
        while k <= self.samples.len() {
            if has_clearance(q, f_rep, self.point(k, leader), xi_max2) {
                return self.cap_at(k);
            }
            k += 1;
        }
        self.cap_at(self.index_of(last))
    }
}

/// What Version III asks of a point besides the cone of eq. 3.5.
pub struct Sight<'a> {
    /// Whether the body at `q` sees point `p` (a free corridor of its width on
    /// the grid); `wide` asks for the wider corridor of the hysteresis margin.
    pub sees: &'a dyn Fn(DVec2, DVec2, bool) -> bool,
    /// A repulsion weaker than this does not shape the cone.
    pub min_repulsion: f64,
    /// A robot closer than this to its CAP rests on it: the cone no longer
    /// holds it there.
    pub arrive: f64,
}

impl TrackLog {
    /// Version III: Version II's search — roll from the last CAP towards the
    /// leader while the next point is clear (ξ_max1), then back while the
    /// current one is not (ξ_max2) — with a clearance that needs more than
    /// the cone. A point is clear when the body sees it along a free corridor
    /// of the grid *and*, unless the repulsion is weaker than
    /// `sight.min_repulsion` or the robot rests on its CAP (closer than
    /// `sight.arrive`), it lies in the cone of eq. 3.5. Zero repulsion alone
    /// is no clearance; a robot resting on its CAP at a turn of the track,
    /// pushed back by the walls of the turn, is no longer held there by the
    /// cone (the deadlock); and a robot on the track returns to the leader
    /// only through the wider corridor of the margin (hysteresis: at the edge
    /// of visibility it does not flip between the two).
    #[must_use]
    pub fn search_v3(
        &self,
        q: DVec2,
        f_rep: DVec2,
        leader: DVec2,
        last: Cap,
        xi: (f64, f64),
        sight: &Sight<'_>,
    ) -> Cap {
        let resting = math::length(self.position(last, leader) - q) < sight.arrive;
        let weak = math::length(f_rep) < sight.min_repulsion || resting;
        let tracking = !last.is_leader();
        let clear = |k: usize, xi_max: f64| {
            let p = self.point(k, leader);
            let wide = k == 0 && tracking;
            (sight.sees)(q, p, wide) && (weak || has_clearance(q, f_rep, p, xi_max))
        };
        let mut k = self.index_of(last);
        while k > 0 && clear(k - 1, xi.0) {
            k -= 1;
        }
        while k <= self.samples.len() {
            if clear(k, xi.1) {
                return self.cap_at(k);
            }
            k += 1;
        }
        self.cap_at(self.index_of(last))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eq. 3.5 as the thesis states it: strictly above ξ_max, and a robot
    /// that feels no repulsion (or stands on the point) is clear.
    #[test]
    fn clearance_is_strict_and_no_repulsion_is_clear() {
        let (q, p) = (DVec2::ZERO, DVec2::new(0.0, 2.0));
        // F̂_rep · (p − q)/|p − q| = 0 exactly: clear above ξ_max = −0.1, not at ξ_max = 0.
        assert!(has_clearance(q, DVec2::new(3.0, 0.0), p, -0.1));
        assert!(!has_clearance(q, DVec2::new(3.0, 0.0), p, 0.0));
        assert!(has_clearance(q, DVec2::ZERO, p, 0.9));
        assert!(has_clearance(q, DVec2::new(0.0, -1.0), q, 0.9));
        assert!(!has_clearance(q, DVec2::new(0.0, -1.0), p, 0.9));
    }

    /// The log's size and its reconfiguration: the newest samples that fit stay.
    #[test]
    fn the_log_counts_its_samples_and_reconfigures_to_the_newest() {
        let mut log = TrackLog::new(5, 1.0);
        assert!(log.is_empty());
        assert_eq!(log.len(), 0);
        for x in 0..4 {
            log.record(DVec2::new(f64::from(x), 0.0));
        }
        assert!(!log.is_empty());
        assert_eq!(log.len(), 4);
        log.reconfigure(2, 3.0);
        assert_eq!(log.len(), 2);
        let kept: alloc::vec::Vec<f64> = log.samples().map(|(_, p)| p.x).collect();
        assert_eq!(kept, [3.0, 2.0]);
        // The new spacing: 2 m from the last sample is not far enough now.
        log.record(DVec2::new(5.0, 0.0));
        assert_eq!(log.len(), 2);
        log.record(DVec2::new(6.0, 0.0));
        assert_eq!(log.samples().next().map(|(_, p)| p.x), Some(6.0));
    }

    /// Leader walked along y = 0 from x = 0 to x = 10, then up to (10, 10).
    fn l_shaped_log() -> TrackLog {
        let mut log = TrackLog::new(100, 1.0);
        for x in 0..=10 {
            log.record(DVec2::new(f64::from(x), 0.0));
        }
        for y in 1..=10 {
            log.record(DVec2::new(10.0, f64::from(y)));
        }
        log
    }

    #[test]
    fn clearance_is_the_cone_test_of_eq_3_5() {
        let q = DVec2::ZERO;
        let push_left = DVec2::new(-5.0, 0.0);
        assert!(
            !has_clearance(q, push_left, DVec2::new(10.0, 0.0), -0.8),
            "obstacle straight ahead"
        );
        assert!(
            has_clearance(q, push_left, DVec2::new(0.0, 10.0), -0.8),
            "sideways is clear"
        );
        assert!(
            has_clearance(q, DVec2::ZERO, DVec2::new(10.0, 0.0), -0.8),
            "no repulsion, clear"
        );
    }

    #[test]
    fn log_samples_by_distance_and_drops_the_oldest() {
        let mut log = TrackLog::new(3, 1.0);
        log.record(DVec2::ZERO);
        log.record(DVec2::new(0.5, 0.0));
        assert_eq!(log.len(), 1, "0.5 m is below the spacing");
        for x in 1..=5 {
            log.record(DVec2::new(f64::from(x), 0.0));
        }
        let xs: alloc::vec::Vec<f64> = log.samples().map(|(_, p)| p.x).collect();
        assert_eq!(xs, [5.0, 4.0, 3.0]);
        // The distance from the last sample, wherever the log is.
        log.record(DVec2::new(5.5, 0.5));
        assert_eq!(
            log.samples().next(),
            Some((5, DVec2::new(5.0, 0.0))),
            "0.71 m on"
        );
        log.record(DVec2::new(5.0, 1.0));
        assert_eq!(
            log.samples().next(),
            Some((6, DVec2::new(5.0, 1.0))),
            "1 m on"
        );
    }

    #[test]
    fn version_one_searches_back_from_the_leader() {
        let log = l_shaped_log();
        let leader = DVec2::new(10.0, 10.0);
        // A robot at (5, 5) behind a wall that pushes it towards −x+−y: the leader
        // and the vertical leg (dot with the push is below −0.8) are not clear.
        let q = DVec2::new(5.0, 5.0);
        let f_rep = DVec2::new(-1.0, -1.0);
        let cap = log.search_v1(q, f_rep, leader, -0.8);
        let p = log.position(cap, leader);
        assert!(has_clearance(q, f_rep, p, -0.8));
        assert_ne!(cap, Cap::Leader);
        // Every newer point fails.
        let mut found = false;
        for (seq, s) in log.samples() {
            if Cap::Sample(seq) == cap {
                found = true;
                break;
            }
            assert!(
                !has_clearance(q, f_rep, s, -0.8),
                "newer point {s} would have been chosen"
            );
        }
        assert!(found);
    }

    #[test]
    fn version_two_starts_from_the_last_cap_and_tracks_by_sequence() {
        let mut log = l_shaped_log();
        let leader = DVec2::new(10.0, 10.0);
        let q = DVec2::new(5.0, 5.0);
        let f_rep = DVec2::new(-1.0, -1.0);
        let cap = log.search_v2(q, f_rep, leader, Cap::Leader, -0.8, -0.4);
        let p = log.position(cap, leader);
        assert!(
            has_clearance(q, f_rep, p, -0.4),
            "the CAP passes the stricter test"
        );
        // New samples shift indices but not the CAP's position.
        log.record(DVec2::new(10.0, 11.0));
        log.record(DVec2::new(10.0, 12.0));
        assert_eq!(log.position(cap, leader), p);
        // With no repulsion it rolls all the way up to the leader.
        assert_eq!(
            log.search_v2(q, DVec2::ZERO, leader, cap, -0.8, -0.4),
            Cap::Leader
        );
    }

    #[test]
    fn version_three_needs_sight_and_returns_to_the_leader_only_with_margin() {
        let log = l_shaped_log();
        let leader = DVec2::new(10.0, 10.0);
        let q = DVec2::new(5.0, 5.0);
        // A wall between q and everything with x > 6 except the lower leg's start.
        let blocked = |p: DVec2| p.x > 6.0 && p.y > 0.5;
        let sees_fn = move |_: DVec2, p: DVec2, _wide: bool| !blocked(p);
        let sight = Sight {
            sees: &sees_fn,
            min_repulsion: 0.5,
            arrive: 0.5,
        };
        // No repulsion: Version II rolls all the way to the leader; Version III
        // stops where the wall blocks the sight.
        assert_eq!(
            log.search_v2(q, DVec2::ZERO, leader, Cap::Leader, -0.8, -0.4),
            Cap::Leader
        );
        let cap = log.search_v3(q, DVec2::ZERO, leader, Cap::Leader, (-0.8, -0.4), &sight);
        let p = log.position(cap, leader);
        assert!(!blocked(p), "the CAP {p} is in sight");
        assert_ne!(cap, Cap::Leader);
        // Hysteresis: a tracking robot that sees the leader only through the
        // narrow corridor stays on the track; through the wide one it returns.
        let narrow = |_: DVec2, _: DVec2, wide: bool| !wide;
        let narrow = Sight {
            sees: &narrow,
            min_repulsion: 0.5,
            arrive: 0.5,
        };
        let on_track = log.cap_at(3);
        let stay = log.search_v3(q, DVec2::ZERO, leader, on_track, (-0.8, -0.4), &narrow);
        // It rolls up the track through the narrow corridor to the newest
        // sample; only the step to the leader needs the wide one.
        assert_eq!(stay, log.cap_at(1));
        let all = |_: DVec2, _: DVec2, _: bool| true;
        let all = Sight {
            sees: &all,
            min_repulsion: 0.5,
            arrive: 0.5,
        };
        assert_eq!(
            log.search_v3(q, DVec2::ZERO, leader, on_track, (-0.8, -0.4), &all),
            Cap::Leader
        );
        // A weak repulsion (0.42 N, below the 0.5 N threshold) pointing away
        // from the leader does not block it, even with a strict ξ_max2; a
        // strong one in the same direction does.
        let weak = DVec2::new(-0.3, -0.3);
        assert_eq!(
            log.search_v3(q, weak, leader, Cap::Leader, (-0.8, 0.9), &all),
            Cap::Leader,
            "below the threshold the cone is ignored"
        );
        assert_ne!(
            log.search_v3(q, weak * 10.0, leader, Cap::Leader, (-0.8, 0.9), &all),
            Cap::Leader
        );
    }

    #[test]
    fn version_three_rolls_up_only_through_newer_points_in_sight() {
        // The log's newest samples run down from (10, 10): cap_at(1) is (10, 10),
        // cap_at(2) (10, 9), cap_at(3) (10, 8), cap_at(4) (10, 7).
        let log = l_shaped_log();
        let leader = DVec2::new(10.0, 10.0);
        let q = DVec2::new(5.0, 5.0);
        let search = |blocked: DVec2| {
            let sees = move |_: DVec2, p: DVec2, _: bool| (p - blocked).length() > 1e-9;
            let sight = Sight {
                sees: &sees,
                min_repulsion: 0.5,
                arrive: 0.5,
            };
            log.search_v3(q, DVec2::ZERO, leader, log.cap_at(3), (-0.8, -0.4), &sight)
        };
        assert_eq!(log.position(log.cap_at(2), leader), DVec2::new(10.0, 9.0));
        // The next newer point hidden: the robot keeps its CAP.
        assert_eq!(search(DVec2::new(10.0, 9.0)), log.cap_at(3));
        // Its own CAP hidden but the newer ones in sight: up to the leader.
        assert_eq!(search(DVec2::new(10.0, 8.0)), Cap::Leader);
    }
}
