//! The cost models and their encodings: the UAV's limits ([`uav`]), the flight model's cost
//! of a path ([`cost`]), the flight model's objective over decision vectors in either
//! encoding ([`problem`]), the SPSO authors' comparison model ([`spso2021`]), what the
//! lattice search sees of a model ([`segments`]), where a pass records the rules a path
//! breaks ([`violations`]), and waypoints an autopilot flies
//! ([`waypoints`]).

pub mod cost;
pub mod problem;
pub mod segments;
pub mod spso2021;
pub mod uav;
pub mod violations;
pub mod waypoints;
