# TRPO-EXP with #Exploration's count bonus (Tang et al. 2017): SimHash codes of the normalised
# observation (novelty.simhash_bits), bonus 1/sqrt(n); the rest as the RND config.
base: trpo_rnd_cheetah.yaml
novelty:
  model: simhash
