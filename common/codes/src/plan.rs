//! The planner's codes (`PlanRequest` and `PlanResponse` fields).

code_enum! {
    /// How a `PlanRequest` wants the path found (`PlanRequest::method` codes).
    PlanMethod: u8 {
        /// The straight line in joint space.
        Straight = 0 => "straight",
        /// Least `∫|Z2 dq|` plus a small length weight, by graph search on the map.
        HotSpot = 1 => "hot_spot",
        /// Rotate the spacecraft about the start end-effector point, then follow the start's
        /// zero-disturbance line (planar two-joint arms).
        Relocate = 2 => "relocate",
        /// Stay inside `Ker(Z2)` (redundant arms): to a joint goal (the paper's method) or
        /// to an inertial end-effector goal.
        ZeroDisturbance = 3 => "zero_disturbance",
    }
}

code_enum! {
    /// Velocity profile along the path (`PlanRequest::profile` codes).
    PlanProfile: u8 {
        ConstantAcceleration = 0 => "constant_acceleration",
        HalfSine = 1 => "half_sine",
        MinimumJerk = 2 => "minimum_jerk",
    }
}

code_enum! {
    /// What the spacecraft does during an end-effector goal (`PlanRequest::base` codes).
    PlanBase: u8 {
        /// Held in place by its control system.
        Held = 0 => "held",
        /// Free floating at zero momentum.
        FreeFloating = 1 => "free_floating",
    }
}

code_enum! {
    /// Which goal a `PlanRequest` gives (`PlanRequest::goal_kind` codes).
    PlanGoal: u8 {
        /// `PlanRequest::to` (joint values).
        Joints = 0 => "joints",
        /// `PlanRequest::goal_ee_n_m` (inertial end-effector position).
        EndEffector = 1 => "end_effector",
    }
}

code_enum! {
    /// The outcome of a request (`PlanResponse::status` codes).
    PlanStatus: u8 {
        /// Planned; the metrics and waypoints are valid.
        Planned = 0 => "planned",
        /// The request itself is malformed (unknown code, wrong joint count, non-finite
        /// value).
        InvalidRequest = 1 => "invalid_request",
        /// The method does not apply to this model or goal.
        Unsupported = 2 => "unsupported",
        /// The end-effector goal is out of the arm's reach.
        OutOfReach = 3 => "out_of_reach",
        /// The method found no path (e.g. no zero-disturbance path reaches the goal).
        NotFound = 4 => "not_found",
        /// Anything else failed (kernel, integration); see the note.
        Failed = 5 => "failed",
        /// Planned, but the paper's joint-goal method stopped short of the joint goal
        /// (`residual_rad`); the metrics and waypoints are valid.
        StoppedShort = 6 => "stopped_short",
        /// Not planned: the planner is computing another plan; ask again later.
        Busy = 7 => "busy",
        /// Not planned: cancelled by a cancel request or by the planner's shutdown.
        Cancelled = 8 => "cancelled",
    }
}
