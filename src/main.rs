fn main() {
    println!("lmisyn");
}
