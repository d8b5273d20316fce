kobito_bench(sim_bench SOURCES sim_bench.cpp LIBS kobito::sim)
