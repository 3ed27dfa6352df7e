# The paper's setup (Faria et al. 2015, sec. 5.1): written by the simulator work.
