//! The `signbot_msgs` interfaces of `msgs/`, field for field in the order of their files (CDR
//! has no field names: order is the format).

use super::Message;
use serde::{Deserialize, Serialize};

/// `signbot_msgs/msg/SignScore`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SignScore {
    /// Sign name.
    pub sign: String,
    /// `policy` or `retarget`.
    pub controller: String,
    /// Sum of per-step rewards while it played.
    pub score: f64,
    /// Physics steps it took.
    pub steps: u32,
    /// score / steps.
    pub mean_reward: f64,
}

impl Message for SignScore {
    const TYPE: &'static str = "signbot_msgs/msg/SignScore";
}

/// `signbot_msgs/msg/Status`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Status {
    /// idle, blending, signing, returning or fault.
    pub phase: String,
    /// Request in progress (0: none).
    pub request_id: u64,
    /// Sign playing.
    pub sign: String,
    /// Its index in the request.
    pub sign_index: u32,
    /// Progress through the request.
    pub progress: f64,
    /// Largest tracking error (rad).
    pub tracking_error: f64,
    /// Last fault.
    pub fault: String,
}

impl Message for Status {
    const TYPE: &'static str = "signbot_msgs/msg/Status";
}

/// `signbot_msgs/srv/PerformSign` request.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PerformSignRequest {
    /// Sign names, in order.
    pub signs: Vec<String>,
    /// Playback speed.
    pub speed: f64,
}

impl Message for PerformSignRequest {
    const TYPE: &'static str = "signbot_msgs/srv/PerformSign_Request";
}

/// `signbot_msgs/srv/PerformSign` response.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PerformSignResponse {
    /// True if every sign was performed.
    pub success: bool,
    /// What happened, or why refused.
    pub message: String,
    /// Sum of the signs' scores.
    pub score: f64,
    /// Seconds from request to idle.
    pub duration: f64,
    /// Per sign.
    pub scores: Vec<SignScore>,
}

impl Message for PerformSignResponse {
    const TYPE: &'static str = "signbot_msgs/srv/PerformSign_Response";
}

/// `signbot_msgs/srv/ListSigns` request (empty; CDR writes one padding byte, as ROS does for
/// empty structs).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ListSignsRequest {
    /// rosidl adds this member to empty messages.
    pub structure_needs_at_least_one_member: u8,
}

impl Message for ListSignsRequest {
    const TYPE: &'static str = "signbot_msgs/srv/ListSigns_Request";
}

/// `signbot_msgs/srv/ListSigns` response.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ListSignsResponse {
    /// Sign names.
    pub names: Vec<String>,
    /// Where each comes from.
    pub sources: Vec<String>,
}

impl Message for ListSignsResponse {
    const TYPE: &'static str = "signbot_msgs/srv/ListSigns_Response";
}

/// `signbot_msgs/action/Perform` goal.
pub type PerformGoal = PerformSignRequest;

/// `signbot_msgs/action/Perform` result.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PerformResult {
    /// True if every sign was performed.
    pub success: bool,
    /// What happened.
    pub message: String,
    /// Per sign.
    pub scores: Vec<SignScore>,
    /// Seconds from goal to idle.
    pub duration: f64,
}

/// `signbot_msgs/action/Perform` feedback.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PerformFeedback {
    /// Sign playing.
    pub current_sign: String,
    /// Its index in the goal.
    pub sign_index: u32,
    /// Progress through the goal.
    pub progress: f64,
    /// Largest tracking error (rad).
    pub tracking_error: f64,
}

/// `std_srvs/srv/Trigger` request (empty).
pub type TriggerRequest = ListSignsRequest;

/// `std_srvs/srv/Trigger` response.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TriggerResponse {
    /// Whether it worked.
    pub success: bool,
    /// What happened.
    pub message: String,
}

impl From<&crate::perform::SignScore> for SignScore {
    fn from(s: &crate::perform::SignScore) -> Self {
        SignScore {
            sign: s.sign.clone(),
            controller: s.controller.clone(),
            score: s.score,
            steps: s.steps.min(u32::MAX as u64) as u32,
            mean_reward: s.mean_reward,
        }
    }
}

impl PerformSignResponse {
    /// The response for a finished request.
    pub fn from_outcome(o: &crate::perform::Outcome) -> Self {
        PerformSignResponse {
            success: o.success,
            message: o.message.clone(),
            score: o.score(),
            duration: o.duration,
            scores: o.signs.iter().map(SignScore::from).collect(),
        }
    }

    /// The response for a refused request.
    pub fn refused(why: &str) -> Self {
        PerformSignResponse {
            success: false,
            message: why.into(),
            ..Default::default()
        }
    }
}
