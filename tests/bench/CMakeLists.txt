kobito_bench(sim_bench SOURCES sim_bench.cpp LIBS kobito::sim)
kobito_bench(animation_bench SOURCES animation_bench.cpp LIBS kobito::animation)
