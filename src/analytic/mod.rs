//! Analytic models of the paper: distributions (Kiang, generalized gamma, Ferenc–Neda,
//! exponential), their radius transforms, Meijer-G and the stereology curves.
