fn main() {
    fmi2_export::codegen::generate("InverseKinematics");
}
