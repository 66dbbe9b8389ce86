//! The supervisory pitch controller (paper Fig. 10): block A, the blend f of
//! eq. (21a) and Sat A, one reference per corner. A pure library.
