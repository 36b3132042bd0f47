<robot name="tiny"><link name="only"/></robot>
