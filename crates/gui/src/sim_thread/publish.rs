//! What the loop's thread publishes: the world as the view draws it and the snapshot.

use super::*;

impl Worker {
    /// The world as the view draws it, from the plant's current state.
    pub(super) fn world(&mut self) -> WorldView {
        let mut world = WorldView {
            sphere_radius: self.sim.as_ref().map_or(0.0, |s| s.sphere().radius),
            floor_z: self.floor_z,
            plane_anchor: self.plane_anchor,
            ..WorldView::default()
        };
        let Some(simulation) = &self.sim else {
            // No loop (it panicked): keep the frames where they were last drawn.
            world.frame_poses = self.data.frame_pose.clone();
            return world;
        };
        let model = simulation.model();
        let qd = &simulation.record().q_desired;
        if simulation.ticks_done() > 0
            && qd.len() == model.dof()
            && simulation.q().iter().all(|v| v.is_finite())
            && qd.iter().all(|v| v.is_finite())
        {
            // The same kinematics data serves both poses: desired first, actual last, so
            // `self.data` keeps the actual frames for a stopped loop (above).
            dynamics::forward_kinematics(model, &mut self.data, qd);
            world.desired_poses = self.data.frame_pose.clone();
        }
        // The arm of the last tick's record, the instant the forces and values shown are
        // of (the plant has moved one period on).
        let q = if simulation.ticks_done() > 0 {
            simulation.record().q.as_slice()
        } else {
            simulation.q()
        };
        if q.len() == model.dof() && q.iter().all(|v| v.is_finite()) {
            dynamics::forward_kinematics(model, &mut self.data, q);
        }
        world.frame_poses = self.data.frame_pose.clone();
        let plane = simulation.plane();
        world.plane_point = plane.point;
        world.plane_normal = plane.normal;
        let r = simulation.record();
        world.sphere_centre = r.sphere_centre;
        world.in_contact = r.in_contact;
        world.contact_point = r.contact_point;
        world.force = r.force;
        world.wall = self.scenario.obstacle.enabled;
        if let Some(cw) = simulation.collision_world() {
            world.obstacles = (0..cw.obstacles.len())
                .map(|i| {
                    let (rotation, position) = cw.obstacle_pose(i);
                    ObstaclePose { rotation, position }
                })
                .collect();
        }
        world.contacts = r
            .contacts
            .iter()
            .map(|c| ContactArrow {
                point: c.point,
                force: c.force,
            })
            .collect();
        world.push = simulation.grab().and_then(|g| {
            let &(force, point) = r.pushes.get(g.entry)?;
            Some(crate::obstacles::PushArrow {
                point,
                force,
                target: g.target,
            })
        });
        world
    }

    /// The name of the link moved by joint `index` (the collision shapes' link name when
    /// there are any, the joint's name otherwise).
    pub(super) fn link_name(&self, index: Option<usize>) -> Option<String> {
        let index = index?;
        let sim = self.sim.as_ref()?;
        let shape = sim
            .collision_world()
            .and_then(|w| w.links.iter().find(|l| l.body == Some(index)));
        Some(match shape {
            Some(l) => l.link.clone(),
            None => format!(
                "{}'s link",
                self.joint_names.get(index).map_or("?", String::as_str)
            ),
        })
    }

    pub(super) fn snapshot(&mut self) -> Snapshot {
        let world = self.world();
        let (s, fs, normal_force) = match &self.sim {
            Some(sim) if sim.ticks_done() > 0 => {
                let r = sim.record();
                (r.s, r.fs, r.normal_force)
            }
            _ => (0.0, 1.0, 0.0),
        };
        let (verdicts, iso_verdict) = match &self.sim {
            Some(sim) => sim.verdicts(),
            None => (Vec::new(), "-"),
        };
        let obstacles = self.sim.as_ref().and_then(|s| s.collision_world());
        let obstacle_names = obstacles.map_or_else(Vec::new, |w| {
            w.obstacles.iter().map(|o| o.name.clone()).collect()
        });
        let obstacle_offsets = self
            .sim
            .as_ref()
            .map_or_else(Vec::new, |s| s.live_settings().obstacle_offsets);
        let record = self
            .sim
            .as_ref()
            .filter(|s| s.ticks_done() > 0)
            .map(|s| s.record());
        let contact_link = self.link_name(record.and_then(|r| r.contact_link));
        let contact_link_estimate = self.link_name(record.and_then(|r| r.contact_link_estimate));
        Snapshot {
            generation: self.generation,
            status: self.status.clone(),
            t: self.shown_time(),
            s,
            fs,
            normal_force,
            duration: self.scenario.simulation.duration,
            period: self.period(),
            ticks: self.sim.as_ref().map_or(0, |s| s.ticks_done() as u64),
            real_time_factor: self.real_time_factor,
            last_run_factor: self.last_run_factor,
            world,
            settings: self
                .sim
                .as_ref()
                .map_or_else(|| self.settings.clone(), |s| s.live_settings()),
            speed: self.speed,
            estimators: ESTIMATORS.to_vec(),
            joint_names: self.joint_names.clone(),
            model_warnings: self
                .model_warnings
                .iter()
                .cloned()
                .chain(self.sim.iter().flat_map(|s| s.warnings().iter().cloned()))
                .collect(),
            scenario_name: self.scenario.source_name().to_owned(),
            scripted_plane: !self.scenario.obstacle.keyframes.is_empty(),
            scenario_mcap: self.scenario.output.mcap,
            obstacle_names,
            obstacle_offsets,
            verdicts,
            iso_verdict,
            contact_link,
            contact_link_estimate,
            approach_names: self.sim.as_ref().map_or_else(Vec::new, |s| {
                s.approach_names().into_iter().map(String::from).collect()
            }),
        }
    }

    pub(super) fn publish(&mut self, shared: &Arc<Mutex<Shared>>) {
        let snapshot = self.snapshot();
        let mut guard = shared.lock().unwrap_or_else(|p| p.into_inner());
        guard.snapshot = snapshot;
        if guard.samples.is_empty() {
            std::mem::swap(&mut guard.samples, &mut self.pending);
        } else {
            guard.samples.append(&mut self.pending);
            if guard.samples.len() > MAX_PENDING_SAMPLES {
                guard.samples.drain(..MAX_PENDING_SAMPLES / 4);
            }
        }
        if self.new_robot {
            guard.robot = Some(self.robot.clone());
            self.new_robot = false;
        }
        guard.notices.append(&mut self.notices);
        guard.frames.append(&mut self.frames);
        if let Some(run) = self.kept.take() {
            guard.overlay = Some(run);
        }
    }
}
