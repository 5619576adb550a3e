//! Prints the A465's assumed inertial preset as a dynamics TOML file (the source of
//! `robots/a465_dynamics.toml`): `cargo run -p arm --example write_dynamics_toml`.

fn main() {
    print!(
        "# CRS A465 inertial model for bowlsand (read by `--dynamics FILE`).\n\
         # ASSUMED values, not CRS data: see arm::dynamics::preset for where each comes from.\n\
         # Links in their Craig DH frames, payload (JR3 + adapter + 3-inch sander) in the\n\
         # flange frame; lengths mm, inertias kg·m² about the centre of mass.\n{}",
        arm::dynamics::dynamic_model_to_toml(&arm::dynamics::DynamicModel::crs_a465())
    );
}
