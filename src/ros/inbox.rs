//! The node's inbox: requests from ROS 2 (`~/perform_sign`, `~/list_signs`, `~/stop` and the
//! `~/perform` action) handed to the performer before each tick, answers and action feedback
//! sent after it.

use crate::interfaces::signbot::*;
use crate::interfaces::*;
use crate::perform::run::{Inbox, PartError};
use crate::perform::{Outcome, Performer, Request, TickRecord};
use ros2_client::action::ActionServer;
use ros2_client::action_msgs::{
    CancelGoalResponse, CancelGoalResponseEnum, GoalId, GoalInfo, GoalStatus, GoalStatusArray,
    GoalStatusEnum,
};
use ros2_client::dds::Server;
use ros2_client::RmwRequestId;
use serde::Deserialize;
use std::collections::HashMap;

/// Requests of one kind read per tick at most (1 kHz of them is about 4 per 240 Hz tick).
const MAX_PER_TICK: usize = 64;

/// The requests waiting at `server`, at most [`MAX_PER_TICK`] (the rest wait a tick).
/// An undecodable one has no request id to answer: it is logged, counted in `dropped` and
/// dropped.
fn take_requests<Q, A>(
    server: &Server<Q, A>,
    what: &str,
    dropped: &mut u64,
) -> Vec<(RmwRequestId, Q)>
where
    Q: ros2_client::Message + 'static,
    A: ros2_client::Message + 'static,
{
    let mut out = Vec::new();
    for _ in 0..MAX_PER_TICK {
        match server.receive_request() {
            Ok(Some(r)) => out.push(r),
            Ok(None) => break,
            Err(e) => {
                *dropped += 1;
                tracing::warn!("dropped a malformed {what} request: {e:?}");
            }
        }
    }
    out
}

/// A request's tokens for the log: the first few, each cut short.
fn brief(signs: &[String]) -> String {
    let mut out: Vec<String> = signs
        .iter()
        .take(4)
        .map(|s| match s.char_indices().nth(24) {
            Some((at, _)) => format!("{}…", &s[..at]),
            None => s.clone(),
        })
        .collect();
    if signs.len() > 4 {
        out.push(format!("… {} in all", signs.len()));
    }
    format!("[{}]", out.join(", "))
}

/// The node's services and action server.
pub struct Servers {
    pub perform: Server<PerformSignRequest, PerformSignResponse>,
    pub list: Server<ListSignsRequest, ListSignsResponse>,
    pub stop: Server<TriggerRequest, TriggerResponse>,
    pub action: ActionServer<PerformGoal, PerformResult, PerformFeedback>,
}

/// Who is waiting for a request's outcome.
enum Waiter {
    Service(RmwRequestId),
    Goal(GoalId),
}

struct GoalRecord {
    info: GoalInfo,
    status: GoalStatusEnum,
    result: Option<PerformResult>,
    waiting: Vec<RmwRequestId>,
}

/// Requests from ROS 2 and who waits for their outcome.
pub struct RosInbox {
    servers: Servers,
    waiting: HashMap<u64, Waiter>,
    goals: Vec<GoalRecord>,
    feedback_every: u64,
    fast: super::FastSwitch,
    /// Undecodable requests dropped so far.
    dropped: u64,
}

impl RosInbox {
    /// An inbox on `servers`, sending action feedback every `feedback_every` ticks, pacing
    /// the loop as `fast` says.
    pub fn new(servers: Servers, feedback_every: u64, fast: super::FastSwitch) -> Self {
        RosInbox {
            servers,
            waiting: HashMap::new(),
            goals: Vec::new(),
            feedback_every: feedback_every.max(1),
            fast,
            dropped: 0,
        }
    }

    fn services(&mut self, performer: &mut Performer) {
        for (id, req) in take_requests(&self.servers.perform, "perform_sign", &mut self.dropped) {
            let request = Request {
                signs: req.signs.clone(),
                speed: req.speed,
            };
            match performer.request(&request) {
                Ok(rid) => {
                    tracing::info!(
                        "request {rid}: perform {:?} at speed {}",
                        req.signs,
                        req.speed
                    );
                    self.waiting.insert(rid, Waiter::Service(id));
                }
                Err(e) => {
                    tracing::warn!("refused {}: {e}", brief(&req.signs));
                    let _ = self
                        .servers
                        .perform
                        .send_response(id, PerformSignResponse::refused(&e.to_string()));
                }
            }
        }
        for (id, _) in take_requests(&self.servers.list, "list_signs", &mut self.dropped) {
            let (names, sources) = performer.list_signs().into_iter().unzip();
            let _ = self
                .servers
                .list
                .send_response(id, ListSignsResponse { names, sources });
        }
        for (id, _) in take_requests(&self.servers.stop, "stop", &mut self.dropped) {
            let stopped = performer.stop();
            let message = if stopped {
                "stopping: returning to idle"
            } else {
                "nothing to stop"
            };
            let _ = self.servers.stop.send_response(
                id,
                TriggerResponse {
                    success: stopped,
                    message: message.into(),
                },
            );
        }
    }

    fn new_goals(&mut self, performer: &mut Performer, now_ns: u64) {
        let now = ros_time(now_ns);
        while let Ok(Some((id, req))) = self.servers.action.receive_goal() {
            let request = Request {
                signs: req.goal.signs.clone(),
                speed: req.goal.speed,
            };
            let accepted = match performer.request(&request) {
                Ok(rid) => {
                    self.waiting.insert(rid, Waiter::Goal(req.goal_id));
                    self.goals.push(GoalRecord {
                        info: GoalInfo {
                            goal_id: req.goal_id,
                            stamp: now,
                        },
                        status: GoalStatusEnum::Executing,
                        result: None,
                        waiting: Vec::new(),
                    });
                    true
                }
                Err(e) => {
                    tracing::warn!("goal refused: {e}");
                    false
                }
            };
            let _ = self.servers.action.send_goal_response(
                id,
                ros2_client::action::SendGoalResponse {
                    accepted,
                    stamp: now,
                },
            );
            self.publish_statuses();
        }
    }

    fn cancels(&mut self, performer: &mut Performer) {
        while let Ok(Some((id, req))) = self.servers.action.receive_cancel_request() {
            let mirror: Option<CancelMirror> =
                cdr_encoding::from_bytes::<CancelMirror, byteorder::LittleEndian>(&cdr_body(&req))
                    .ok()
                    .map(|(m, _)| m);
            let all = mirror.as_ref().is_none_or(|m| {
                m.goal_info.goal_id.uuid.is_nil() && m.goal_info.stamp == Time::default()
            });
            let mut canceling = Vec::new();
            for g in self
                .goals
                .iter_mut()
                .filter(|g| g.status == GoalStatusEnum::Executing)
            {
                if all
                    || mirror
                        .as_ref()
                        .is_some_and(|m| m.goal_info.goal_id == g.info.goal_id)
                {
                    g.status = GoalStatusEnum::Canceling;
                    canceling.push(g.info.clone());
                }
            }
            if !canceling.is_empty() {
                performer.stop();
            }
            let return_code = if canceling.is_empty() {
                CancelGoalResponseEnum::UnknownGoal
            } else {
                CancelGoalResponseEnum::None
            };
            let _ = self.servers.action.send_cancel_response(
                id,
                CancelGoalResponse {
                    return_code,
                    goals_canceling: canceling,
                },
            );
            self.publish_statuses();
        }
    }

    fn result_requests(&mut self) {
        while let Ok(Some((id, req))) = self.servers.action.receive_result_request() {
            match self
                .goals
                .iter_mut()
                .find(|g| g.info.goal_id == req.goal_id)
            {
                Some(g) => match &g.result {
                    Some(r) => {
                        let _ = self.servers.action.send_result(
                            id,
                            ros2_client::action::GetResultResponse {
                                status: g.status,
                                result: r.clone(),
                            },
                        );
                    }
                    None => g.waiting.push(id),
                },
                None => {
                    let _ = self.servers.action.send_result(
                        id,
                        ros2_client::action::GetResultResponse {
                            status: GoalStatusEnum::Unknown,
                            result: PerformResult {
                                success: false,
                                message: "unknown goal".into(),
                                ..Default::default()
                            },
                        },
                    );
                }
            }
        }
    }

    fn publish_statuses(&self) {
        let status_list = self
            .goals
            .iter()
            .rev()
            .take(20)
            .map(|g| GoalStatus {
                goal_info: g.info.clone(),
                status: g.status,
            })
            .collect();
        let _ = self
            .servers
            .action
            .send_goal_statuses(GoalStatusArray { status_list });
    }

    fn answer(&mut self, outcome: &Outcome) {
        tracing::info!(
            "request {}: {} (score {:.1})",
            outcome.id,
            outcome.message,
            outcome.score()
        );
        match self.waiting.remove(&outcome.id) {
            Some(Waiter::Service(id)) => {
                let _ = self
                    .servers
                    .perform
                    .send_response(id, PerformSignResponse::from_outcome(outcome));
            }
            Some(Waiter::Goal(goal)) => {
                if let Some(g) = self.goals.iter_mut().find(|g| g.info.goal_id == goal) {
                    g.status = match (outcome.success, g.status) {
                        (true, _) => GoalStatusEnum::Succeeded,
                        (false, GoalStatusEnum::Canceling) => GoalStatusEnum::Canceled,
                        (false, _) => GoalStatusEnum::Aborted,
                    };
                    let result = PerformResult {
                        success: outcome.success,
                        message: outcome.message.clone(),
                        scores: outcome.signs.iter().map(SignScore::from).collect(),
                        duration: outcome.duration,
                    };
                    for id in g.waiting.drain(..) {
                        let _ = self.servers.action.send_result(
                            id,
                            ros2_client::action::GetResultResponse {
                                status: g.status,
                                result: result.clone(),
                            },
                        );
                    }
                    g.result = Some(result);
                }
                self.publish_statuses();
                // Keep the most recent goals' results for late result requests.
                if self.goals.len() > 100 {
                    self.goals.drain(..self.goals.len() - 100);
                }
            }
            None => {}
        }
    }
}

impl Inbox for RosInbox {
    fn dropped_requests(&self) -> u64 {
        self.dropped
    }

    fn paced(&self) -> Option<bool> {
        Some(!self.fast.fast())
    }
    fn before_tick(&mut self, performer: &mut Performer, stamp_ns: u64) -> Result<(), PartError> {
        self.services(performer);
        self.new_goals(performer, stamp_ns);
        self.cancels(performer);
        self.result_requests();
        Ok(())
    }

    fn after_tick(&mut self, record: &TickRecord, finished: &[Outcome]) -> Result<(), PartError> {
        if record.tick.is_multiple_of(self.feedback_every) {
            if let Some(Waiter::Goal(goal)) = record.request.and_then(|r| self.waiting.get(&r)) {
                let _ = self.servers.action.send_feedback(*goal, feedback(record));
            }
        }
        for outcome in finished {
            self.answer(outcome);
        }
        Ok(())
    }

    fn finish(&mut self) {
        // Whoever still waits gets an answer.
        for (_, w) in self.waiting.drain() {
            if let Waiter::Service(id) = w {
                let _ = self.servers.perform.send_response(
                    id,
                    PerformSignResponse::refused("the node is shutting down"),
                );
            }
        }
    }
}

fn feedback(r: &TickRecord) -> PerformFeedback {
    PerformFeedback {
        current_sign: r.sign.as_ref().map(|s| s.1.clone()).unwrap_or_default(),
        sign_index: r.sign.as_ref().map(|s| s.0 as u32).unwrap_or(0),
        progress: r.progress,
        tracking_error: r.tracking_error,
    }
}

/// Cancel requests carry their goal in a field ros2-client keeps private; its serialised form
/// is public, so read it through a mirror struct.
#[derive(Deserialize)]
struct CancelMirror {
    goal_info: GoalInfoMirror,
}

#[derive(Deserialize)]
struct GoalInfoMirror {
    goal_id: GoalId,
    stamp: Time,
}

fn ros_time(ns: u64) -> ros2_client::builtin_interfaces::Time {
    ros2_client::builtin_interfaces::Time::from_nanos(ns.min(i64::MAX as u64) as i64)
}
