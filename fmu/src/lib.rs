//! FMI 2.0 co-simulation FMUs: RPS3InverseDynamics and RPS3ForwardDynamics
