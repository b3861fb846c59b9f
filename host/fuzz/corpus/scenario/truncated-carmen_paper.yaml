# CARMEN's training set (paper, sec. 3.1): one turbulent layer placed at 155 altitudes evenly
# spaced from 0 to 15500 m, 1000 random screens each, r0 = 0.12 m, L0 = 30 m.
# Note: the paper says "155 altitudes ranging from 0 m to 15500 m with 150 m resolution", which
# cannot all hold: 155 evenly spaced altitudes over 0-15500 m are 100.6 m apart (and 150 m
# steps would give 104 al