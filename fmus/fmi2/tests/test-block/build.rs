fn main() {
    fmi2_export::codegen::generate("Fmi2TestBlock");
}
