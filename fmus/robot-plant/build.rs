//! Generates the value-reference constants from modelDescriptions/RobotPlant.xml.
fn main() {
    fmi2_export::codegen::generate("RobotPlant");
}
