"""The URDF's <collision> elements of each link capsule: the one reading both tests share."""


def capsule_elements(urdf, model):
    """
    Return per capsule of ``model`` (a BodyModel) its three <collision> elements.

    ``urdf``: the robot's URDF loaded by yourdfpy. The elements are the cylinder, the sphere
    at the capsule's start and the one at its end, in the order robot_to_urdf writes them,
    three to a capsule in each link; there are no others.
    """
    links = {link.name: link for link in urdf.robot.links}
    used = {}
    elements = []
    for capsule in model.capsules:
        k = used.get(capsule.name, 0)
        used[capsule.name] = k + 1
        elements.append(links[capsule.name].collisions[3 * k:3 * k + 3])
    assert sum(len(link.collisions) for link in links.values()) == 3 * len(model)
    return elements
