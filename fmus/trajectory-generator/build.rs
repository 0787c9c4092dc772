//! Generates the value-reference constants from modelDescriptions/TrajectoryGenerator.xml.
fn main() {
    fmi2_export::codegen::generate("TrajectoryGenerator");
}
