"""The shared time step of every solver: contact laws, the active set, the lumped pantograph,
the Newmark constants, small vector kernels, the results and signals, the line excitation."""
