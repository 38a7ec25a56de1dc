# Stage 1, objects: CoACD prototypes of the unseen shapes and one variant table per
# (robot, suite, family). Each rule sees only its slice of config.objects as params,
# so an edited range reruns only the tables that sample it.


rule object_prototype:
    """Sample one unseen shape's dimensions (or load a user mesh) and decompose it with CoACD."""
    input:
        mesh=lambda wc: rule_params.prototype_mesh_input(config, wc.shape),
    output:
        f"{RESULTS}/objects/prototypes/{{shape}}/{{k}}.json",
    log:
        f"{LOGS}/objects/prototypes/{{shape}}/{{k}}.log",
    benchmark:
        f"{BENCH}/objects/prototypes/{{shape}}/{{k}}.tsv"
    params:
        code=rule_params.source_hash("objects"),
        shape=lambda wc: rule_params.prototype_params(config, wc.shape),
        coacd=config["objects"]["coacd"],
    script:
        "../scripts/object_prototype.py"


rule variant_table:
    """Sample the seeded variant table (one row per evaluation episode) of one suite."""
    input:
        prototypes=lambda wc: rule_params.table_prototypes(
            config, wc.suite, wc.family, RESULTS
        ),
    output:
        f"{RESULTS}/objects/{{robot}}/{{suite}}/{{family}}.csv",
    log:
        f"{LOGS}/objects/{{robot}}/{{suite}}/{{family}}.log",
    benchmark:
        f"{BENCH}/objects/{{robot}}/{{suite}}/{{family}}.tsv"
    params:
        code=rule_params.source_hash("objects"),
        objects=lambda wc: rule_params.variant_params(
            config, wc.robot, wc.suite, wc.family
        ),
        seed=config["simulation"]["seed"],
    script:
        "../scripts/variant_table.py"


rule objects:
    """Every variant table and prototype of every configured robot."""
    input:
        [
            f"{RESULTS}/objects/{robot}/{suite}/{family}.csv"
            for robot in ROBOTS
            for suite, family in suite_family_pairs()
        ],
