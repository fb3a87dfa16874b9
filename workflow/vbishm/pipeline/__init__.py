"""What runs while Snakemake does: guards, the job helper, code digests, the scrub.

The guards of a study's folder, the job helper of the thin scripts, the code digests, the
closing hint and the scrub.
"""
