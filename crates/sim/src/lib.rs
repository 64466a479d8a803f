//! MuJoCo scenes for hand plus object: the paper's and the six-direction success protocols, displacement, position-drive settling.
