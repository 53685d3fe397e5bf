map: {ascii: "....\n....\n", resolution_m: 2}
robots: {poses: [[1, 1, 0], [5, 3, 3.14]]}
