//! Interoperability with DexGraspBench: its grasp records, the Menagerie Shadow Hand mapping, and its six-direction protocol.
